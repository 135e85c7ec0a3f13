"""rosbag2 benchmarks: recorder throughput without loss, and offline analysis of a recorded Table II run.

    .venv/bin/python bench/bench_bag.py [--quick] [--out DIR]

1. Throughput: one in-process publisher (the tag QoS: reliable, keep_last
   10000) sends N EncounterTags at a target rate into the recorder *process*;
   the recorder is SIGTERMed (drain + close) and the bag's tag count is
   compared with N.  Rates: 10k, 20k, 40k tags/s and unpaced.
2. Table II: a real ROS run recorded by the recorder process - in-process
   emulator (d3, 250 biobots, 400 s of sim time, Table II phases
   NM/WF/RW/WF published on /controller/phase and held on; tau_exit set in
   the swarm directly at each phase start, as the controller's parameter
   calls would), then ``swarm-topo analyze`` on the bag (defaults:
   n_events 3000, n_landmarks 100, window 80 s), timed.
"""
from __future__ import annotations

import argparse
import json
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "test"))  # the tests' ROS helpers (test/ros_support.py)
sys.path.insert(0, str(ROOT))
from ros_support import Emulation, next_domain_id, ros_env, set_process_env, start_recorder, stop


def throughput(tmp: Path, rate: float | None, n: int) -> dict:
    import rclpy
    from builtin_interfaces.msg import Time
    from rclpy.experimental import EventsExecutor

    from swarm_topo_msgs.msg import EncounterTag
    from swarm_topo_ros.bag import open_bag
    from swarm_topo_ros.nodes.qos import tag_qos

    domain = next_domain_id()
    set_process_env(tmp, domain)
    bag = tmp / f"tp_{rate or 'max'}"
    rec = start_recorder(bag, ros_env(tmp, domain), flush_period=0.5, log=tmp / "rec.log")
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    node = rclpy.create_node("bench_pub", context=ctx)
    pub = node.create_publisher(EncounterTag, "/encounter_tags", tag_qos())
    ex = EventsExecutor(context=ctx)
    ex.add_node(node)
    while pub.get_subscription_count() < 1:
        ex.spin_once(timeout_sec=0.05)
    time.sleep(0.5)
    msgs = [EncounterTag(stamp=Time(sec=k // 1000, nanosec=(k % 1000) * 1000), observer=k % 250,
                         observed=(k + 1) % 250) for k in range(n)]
    tic = time.perf_counter()
    for k, m in enumerate(msgs):
        if rate and k % 100 == 0:
            due = tic + k / rate
            while time.perf_counter() < due:
                pass
        pub.publish(m)
    pub_s = time.perf_counter() - tic
    from rclpy.duration import Duration

    pub.wait_for_all_acked(Duration(seconds=30))
    acked_s = time.perf_counter() - tic
    time.sleep(0.5)
    stop(rec)
    node.destroy_node()
    rclpy.try_shutdown(context=ctx)
    b = open_bag(bag)
    got = b.topics["/encounter_tags"].count if "/encounter_tags" in b.topics else 0
    span = (b.end_ns - b.start_ns) / 1e9
    shutil.rmtree(bag)
    return {"target_rate": rate, "published": n, "recorded": got, "lossless": got == n,
            "publish_rate": n / pub_s, "recorded_rate": got / max(span, 1e-9), "all_acked_s": acked_s}


def table_ii_run(tmp: Path) -> dict:
    from std_msgs.msg import Header

    from swarm_topo_msgs.msg import ControllerPhase
    from swarm_topo_ros.defaults import TABLE_II_AGENTS, TABLE_II_PHASES
    from swarm_topo_ros.nodes.convert import seconds_to_time
    from swarm_topo_ros.nodes.qos import phase_qos

    domain = next_domain_id()
    set_process_env(tmp, domain)
    env = ros_env(tmp, domain)
    bag = tmp / "table_ii"
    rec = start_recorder(bag, env, flush_period=0.5, log=tmp / "rec_t2.log")
    phases = list(TABLE_II_PHASES)
    em = Emulation(domain, arena="d3", agents=TABLE_II_AGENTS, duration=phases[-1].t_end, seed=0,
                   tau_exit=phases[0].tau_exit, min_tag_subscribers=1, controller_hold=True)
    import rclpy

    ctl = rclpy.create_node("bench_controller", context=em.ctx)
    pub = ctl.create_publisher(ControllerPhase, "/controller/phase", phase_qos())
    state = {"k": 0}

    def tick():
        k = state["k"]
        if k < len(phases) and (k == 0 or em.node.t >= phases[k - 1].t_end - 1e-9):
            ph = phases[k]
            if k:  # what the controller's parameter calls to every biobot do
                em.node.swarm.set_tau_exit(np.arange(em.node.swarm.n), ph.tau_exit)
            pub.publish(ControllerPhase(header=Header(stamp=seconds_to_time(em.node.t)), index=k, name=ph.name,
                                        motion=ph.motion, tau_exit=ph.tau_exit, t_start=ph.t_start,
                                        t_end=ph.t_end, n_switched=em.node.swarm.n))
            state["k"] += 1

    ctl.create_timer(0.01, tick)
    em.executor.add_node(ctl)
    tic = time.perf_counter()
    ok = em.run(wall_timeout=900.0)
    run_s = time.perf_counter() - tic
    ph = phases[-1]
    pub.publish(ControllerPhase(header=Header(stamp=seconds_to_time(em.node.t)), index=len(phases) - 1,
                                name=ph.name, motion=ph.motion, tau_exit=ph.tau_exit, t_start=ph.t_start,
                                t_end=ph.t_end, finished=True))
    end = time.monotonic() + 1.5
    while time.monotonic() < end:
        em.executor.spin_once(timeout_sec=0.05)
    stop(rec)
    n_pub = em.tags_published
    em.close()
    from swarm_topo_ros.bag import open_bag

    b = open_bag(bag)
    out = tmp / "analyze_t2"
    tic = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", "swarm_topo_ros.cli", "analyze", str(bag), "--out", str(out)],
                       env=env, capture_output=True, text=True)
    analyze_wall = time.perf_counter() - tic
    if r.returncode:
        raise RuntimeError(r.stderr)
    s = json.loads((out / "summary.json").read_text())
    return {"run_ok": ok, "run_wall_s": run_s, "tags_published": n_pub,
            "tags_recorded": b.topics["/encounter_tags"].count, "events": s["n_events"],
            "bag_bytes": sum(f.stat().st_size for f in b.storage_files), "messages": b.message_count,
            "analyze_process_wall_s": analyze_wall, "read_s": s["timings"]["read_s"],
            "estimate_overall_s": s["timings"]["estimate_s"],
            "phase_estimates_s": sum(p["estimate_s"] for p in s["phases"]),
            "phases": [(p["name"], p["motion"], tuple(p["betti"])) for p in s["phases"]],
            "overall_betti": tuple(s["betti"])}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="small N, no Table II run")
    ap.add_argument("--out", type=Path, default=None, help="keep the bags here (default: a temp dir)")
    args = ap.parse_args()
    tmp = args.out or Path(tempfile.mkdtemp(prefix="bench_bag_"))
    tmp.mkdir(parents=True, exist_ok=True)
    n = 20000 if args.quick else 60000
    rows = []
    for rate in (10000.0, 20000.0, 40000.0, None):
        r = throughput(tmp, rate, n)
        rows.append(r)
        print(f"target {r['target_rate'] or 'unpaced'}: published {r['published']} at {r['publish_rate']:.0f}/s, "
              f"recorded {r['recorded']} ({'lossless' if r['lossless'] else 'LOSS'}) at "
              f"{r['recorded_rate']:.0f}/s", flush=True)
    res = {"throughput": rows}
    if not args.quick:
        t2 = table_ii_run(tmp)
        res["table_ii"] = t2
        print(json.dumps(t2, indent=2))
    res["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    (tmp / "bench_bag.json").write_text(json.dumps(res, indent=2))
    print(f"-> {tmp}/bench_bag.json")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
