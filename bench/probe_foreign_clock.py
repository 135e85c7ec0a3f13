"""Issue 22's foreign-clock probe through the launcher: a clean run and one with Clock(sec=1000000) injected.

A second process on the run's ROS domain waits until the emulator's ``/swarm/status`` passes ``--at`` s of sim
time, then publishes ``rosgraph_msgs/Clock(sec=1000000)`` ``--count`` times on ``/clock``.  The probe prints
both runs' phases (Betti numbers, verdicts), their status and the probed run's ``clock_dropped``, and exits 1
if the phases differ or nothing was dropped.

    .venv/bin/python bench/probe_foreign_clock.py --scenario switching --at 30 --out /tmp/probe_clock

Each run takes what ``swarm-topo run`` takes (about 35 s for Table II on 2 cores).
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
import sys, time
import rclpy
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from builtin_interfaces.msg import Time
from swarm_topo_msgs.msg import SwarmStatus
from swarm_topo_ros.nodes.qos import clock_qos, status_qos
at, count = float(sys.argv[1]), int(sys.argv[2])
rclpy.init()
node = Node("foreign_clock")
pub = node.create_publisher(Clock, "/clock", clock_qos())
seen = []
node.create_subscription(SwarmStatus, "/swarm/status", lambda m: seen.append(m.stamp.sec + m.stamp.nanosec * 1e-9),
                         status_qos())
deadline = time.monotonic() + 300
while time.monotonic() < deadline and not (seen and seen[-1] >= at):
    rclpy.spin_once(node, timeout_sec=0.05)
for _ in range(count):
    pub.publish(Clock(clock=Time(sec=1000000)))
    rclpy.spin_once(node, timeout_sec=0.01)
print(f"injected {count} at sim t = {seen[-1] if seen else None}", flush=True)
time.sleep(1.0)
node.destroy_node()
rclpy.shutdown()
"""


def _run(args, out: Path, domain: int, inject: bool) -> dict:
    env = {**os.environ, "ROS_DOMAIN_ID": str(domain), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    cmd = [sys.executable, "-m", "swarm_topo_ros.cli", "run", "--scenario", args.scenario, "--seed", str(args.seed),
           "--domain-id", str(domain), "--out", str(out)]
    inj = None
    run = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    if inject:
        inj = subprocess.Popen([sys.executable, "-c", INJECTOR, str(args.at), str(args.count)], env=env,
                               stdout=subprocess.PIPE, text=True)
    rc = run.wait(timeout=args.timeout)
    note = inj.communicate(timeout=60)[0].strip() if inj is not None else ""
    summary = json.loads((out / "summary.json").read_text())
    return {"rc": rc, "status": summary["status"], "note": note, "clock_dropped": summary.get("clock_dropped"),
            "phases": [(p.get("name"), p.get("betti"), p.get("verdict")) for p in summary["phases"]]}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", default="switching")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--at", type=float, default=30.0, help="sim time (s) of the injection")
    p.add_argument("--count", type=int, default=20)
    p.add_argument("--domain", type=int, default=71)
    p.add_argument("--timeout", type=float, default=900.0)
    p.add_argument("--out", type=Path, required=True)
    a = p.parse_args(argv)
    tic = time.time()
    clean = _run(a, a.out / "clean", a.domain, False)
    probed = _run(a, a.out / "probed", a.domain + 1, True)
    dropped = sum(n for reasons in (probed["clock_dropped"] or {}).values() for n in reasons.values())
    same = clean["phases"] == probed["phases"]
    print(json.dumps({"clean": clean, "probed": probed, "same_phases": same, "dropped": dropped,
                      "wall_s": round(time.time() - tic, 1)}, indent=1))
    return 0 if same and dropped > 0 and clean["rc"] == 0 and probed["rc"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
