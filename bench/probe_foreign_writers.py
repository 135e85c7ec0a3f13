"""Issue 22's probes through the launcher: a foreign /clock, forged tag pairs, and forged pairs against --tag-auth.

Each probe is a ``swarm-topo run`` of one scenario and seed with a second
process on the run's ROS domain.  The injector waits until the emulator's
``/swarm/status`` passes ``--at`` s of sim time, then:

- ``clock``: publishes ``rosgraph_msgs/Clock(sec=1000000)`` ``--clocks`` times on ``/clock``;
- ``pairs``: publishes ``--pairs`` forged two-sided pairs ``(t, i -> j)``, ``(t, j -> i)`` (valid ids,
  stamps 0.1-0.5 s ahead of the newest status, on the 0.1 s step grid), with zero MACs;
- ``auth``: the same forged pairs into a run with ``--tag-auth``.

It prints each run's rc, status, phases (Betti numbers, verdicts) and counts, and exits 1 unless:
the clean run completes (rc 0); ``clock`` completes with the clean run's phases and counts dropped clock
stamps; ``pairs`` exits non-zero with status "contaminated" and a non-zero ``tags_excess``; ``auth``
completes with the clean run's phases (intervals included), no excess, and every forged tag the base
station received refused as "not authenticated".

    .venv/bin/python bench/probe_foreign_writers.py --scenario switching --at 30 --pairs 5000 --out /tmp/probe

Each run takes what ``swarm-topo run`` takes (about 35 s for Table II on 2 cores);
``test/launch/test_foreign_writers_probe.py`` runs it small.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

INJECTOR = r"""
import random, sys, time
import rclpy
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from builtin_interfaces.msg import Time
from swarm_topo_msgs.msg import EncounterTag, SwarmStatus
from swarm_topo_ros.defaults import ROS
from swarm_topo_ros.nodes.qos import clock_qos, status_qos, tag_qos
kind, at, count = sys.argv[1], float(sys.argv[2]), int(sys.argv[3])
rclpy.init()
node = Node("foreign_writer")
clock_pub = node.create_publisher(Clock, "/clock", clock_qos())
tag_pub = node.create_publisher(EncounterTag, ROS.tag_topic, tag_qos())
seen = []
node.create_subscription(SwarmStatus, ROS.status_topic, lambda m: seen.append(m), status_qos())
deadline = time.monotonic() + 300
while time.monotonic() < deadline and not (seen and seen[-1].stamp.sec + seen[-1].stamp.nanosec * 1e-9 >= at):
    rclpy.spin_once(node, timeout_sec=0.05)
rng = random.Random(11)
first = seen[-1].stamp.sec if seen else None
for k in range(count):
    if kind == "clock":
        clock_pub.publish(Clock(clock=Time(sec=1000000)))
    else:
        st = seen[-1].stamp
        t_ns = (st.sec * 10**9 + st.nanosec) // 10**8 * 10**8 + rng.randint(1, 5) * 10**8
        i, j = rng.sample(range(seen[-1].n_agents), 2)
        stamp = Time(sec=t_ns // 10**9, nanosec=t_ns % 10**9)
        tag_pub.publish(EncounterTag(stamp=stamp, observer=i, observed=j))
        tag_pub.publish(EncounterTag(stamp=stamp, observer=j, observed=i))
    rclpy.spin_once(node, timeout_sec=0.002 if kind != "clock" else 0.01)
print(f"injected {count} {kind} from sim t = {first} to {seen[-1].stamp.sec if seen else None} s", flush=True)
time.sleep(1.0)
node.destroy_node()
rclpy.shutdown()
"""

PROBES = ("clock", "pairs", "auth")


def _run(a, out: Path, domain: int, probe: str | None) -> dict:
    env = {**os.environ, "ROS_DOMAIN_ID": str(domain), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
           "ROS_LOG_DIR": str(out.parent / f"ros_log_{out.name}")}
    cmd = [sys.executable, "-m", "swarm_topo_ros.cli", "run", "--scenario", a.scenario, "--seed", str(a.seed),
           "--domain-id", str(domain), "--out", str(out), "--quiet", "--no-figures"]
    cmd += (["--agents", str(a.agents)] if a.agents else []) + (["--duration", str(a.duration)] if a.duration else [])
    cmd += ["--realtime-factor", str(a.realtime_factor)] if a.realtime_factor else []
    if probe == "auth":
        cmd.append("--tag-auth")
    run = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    inj = None
    if probe is not None:
        kind, count = ("clock", a.clocks) if probe == "clock" else ("pairs", a.pairs)
        inj = subprocess.Popen([sys.executable, "-c", INJECTOR, kind, str(a.at), str(count)], env=env,
                               stdout=subprocess.PIPE, text=True)
    err = run.communicate(timeout=a.timeout)[1]
    note = inj.communicate(timeout=60)[0].strip() if inj is not None else ""
    path = out / "summary.json"
    if not path.exists():
        return {"rc": run.returncode, "status": None, "note": note, "stderr": err[-2000:]}
    s = json.loads(path.read_text())
    return {"rc": run.returncode, "status": s["status"], "note": note, "clock_dropped": s.get("clock_dropped"),
            "tags_excess": s.get("tags_excess"), "tags_rejected": s.get("tags_rejected"),
            "tags_foreign": s["tags_received"] - s["tags_published"],
            "problems": s.get("problems"),
            "phases": [(p.get("name"), p.get("betti"), p.get("verdict"), p.get("intervals")) for p in s["phases"]]}


def check(results: dict, a) -> list[str]:
    """What failed (empty: every probe behaved as issue 22 asks)."""
    clean, bad = results["clean"], []
    if clean["rc"] != 0 or clean["status"] != "complete":
        bad.append(f"clean run: rc {clean['rc']}, status {clean['status']}")
    if "clock" in results:
        r = results["clock"]
        dropped = sum(n for reasons in (r.get("clock_dropped") or {}).values() for n in reasons.values())
        if r["rc"] != 0 or r.get("phases") != clean.get("phases") or dropped == 0:
            bad.append(f"clock: rc {r['rc']}, same phases {r.get('phases') == clean.get('phases')}, dropped {dropped}")
    if "pairs" in results:
        r = results["pairs"]
        if r["rc"] == 0 or r["status"] != "contaminated" or not r.get("tags_excess"):
            bad.append(f"pairs: rc {r['rc']}, status {r['status']}, excess {r.get('tags_excess')}")
    if "auth" in results:
        r = results["auth"]
        # every forged tag the base station received (the rest came after it stopped) is refused as such
        refused = (r.get("tags_rejected") or {}).get("not authenticated", 0)
        if (r["rc"] != 0 or r["status"] != "complete" or r.get("phases") != clean.get("phases")
                or r.get("tags_excess") != 0 or not 0 < refused == r.get("tags_foreign")):
            bad.append(f"auth: rc {r['rc']}, status {r['status']}, same phases {r.get('phases') == clean.get('phases')}"
                       f", excess {r.get('tags_excess')}, refused {refused} of {r.get('tags_foreign')} foreign")
    return bad


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", default="switching")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--agents", type=int, default=None, help="default: the scenario's")
    p.add_argument("--duration", type=float, default=None, help="sim s; default: the scenario's")
    p.add_argument("--realtime-factor", type=float, default=0.0, help="sim s per wall s (0: as fast as possible)")
    p.add_argument("--probes", default=",".join(PROBES), help=f"comma-separated, of {', '.join(PROBES)}")
    p.add_argument("--at", type=float, default=30.0, help="sim time (s) of the injection")
    p.add_argument("--clocks", type=int, default=20, help="foreign Clock(1e6) messages")
    p.add_argument("--pairs", type=int, default=5000, help="forged two-sided pairs")
    p.add_argument("--domains", default="71,72,73,74", help="ROS domains of the runs, comma-separated (clean first)")
    p.add_argument("--timeout", type=float, default=900.0)
    p.add_argument("--out", type=Path, required=True)
    a = p.parse_args(argv)
    probes = [x for x in a.probes.split(",") if x]
    if not set(probes) <= set(PROBES):
        p.error(f"--probes: of {', '.join(PROBES)}")
    domains = [int(d) for d in a.domains.split(",")]
    if len(domains) < len(probes) + 1:
        p.error(f"--domains: {len(probes) + 1} needed")
    tic = time.time()
    results = {"clean": _run(a, a.out / "clean", domains[0], None)}
    for k, probe in enumerate(probes, 1):
        results[probe] = _run(a, a.out / probe, domains[k], probe)
    bad = check(results, a)
    print(json.dumps({**results, "failed": bad, "wall_s": round(time.time() - tic, 1)}, indent=1))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
