"""Issue 22's soak: a long run through the launcher; lossless, and every process's memory flat.

``--phases`` phases alternating RW and WF, ``--phase-s`` s each (default 10 x 200 s = 2000 s of sim
time), the switching scenario's swarm (250 biobots on d3), one ``swarm-topo run``.  The launcher's
``summary.json`` has ``memory_mb`` per process (``launch/memory.py``: resident MB at the start of
stepping, at a quarter of the sim time, at the end, the peak, and ``growth_pct`` from the quarter to the
end).  Prints those and the tag counts; exits 1 unless the run is complete and lossless and every
process's growth is within ``--max-growth`` % (issue 22: 5).

    .venv/bin/python bench/soak.py --out /tmp/soak
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--phases", type=int, default=10)
    p.add_argument("--phase-s", type=float, default=200.0)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--agents", type=int, default=None, help="default: the switching scenario's (250)")
    p.add_argument("--realtime-factor", type=float, default=0.0, help="sim s per wall s (0: as fast as possible)")
    p.add_argument("--max-growth", type=float, default=5.0, help="%% from a quarter of the run to its end")
    p.add_argument("--domain", type=int, default=75)
    p.add_argument("--out", type=Path, required=True)
    a = p.parse_args(argv)
    a.out.mkdir(parents=True, exist_ok=True)
    sched = a.out / "soak.yaml"
    sched.write_text("".join(f"- {{name: P{k}, motion: {'RW' if k % 2 == 0 else 'WF'}, t_start: {k * a.phase_s:g}, "
                             f"t_end: {(k + 1) * a.phase_s:g}}}\n" for k in range(a.phases)))
    run_dir = a.out / "run"
    env = {**os.environ, "ROS_DOMAIN_ID": str(a.domain), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    cmd = [sys.executable, "-m", "swarm_topo_ros.cli", "run", "--scenario", "switching", "--schedule", str(sched),
           "--seed", str(a.seed), "--domain-id", str(a.domain), "--quiet", "--no-figures", "--out", str(run_dir)]
    cmd += ["--agents", str(a.agents)] if a.agents else []
    cmd += ["--realtime-factor", str(a.realtime_factor)] if a.realtime_factor else []
    tic = time.time()
    rc = subprocess.run(cmd, env=env, stdout=subprocess.DEVNULL).returncode
    s = json.loads((run_dir / "summary.json").read_text())
    mem = s.get("memory_mb") or {}
    lossless = s["tags_published"] == s["tags_received"] == s["tags_admitted"] and s["tags_published"] > 0
    flat = bool(mem) and all(m["growth_pct"] is not None and abs(m["growth_pct"]) <= a.max_growth
                             for m in mem.values())
    print(json.dumps({"rc": rc, "status": s["status"], "sim_time_s": s["sim_time_s"], "wall_s": round(time.time() - tic, 1),
                      "realtime_factor": s["realtime_factor"], "tags_published": s["tags_published"],
                      "tags_received": s["tags_received"], "tags_admitted": s["tags_admitted"],
                      "n_barcodes": s["n_barcodes"], "lossless": lossless, "memory_mb": mem, "flat": flat,
                      "phases": [(ph["name"], ph["betti"], ph["verdict"]) for ph in s["phases"]]}, indent=1))
    return 0 if rc == 0 and s["status"] == "complete" and lossless and flat else 1


if __name__ == "__main__":
    sys.exit(main())
