"""Benchmark of the pure simulator (no ROS): simulated seconds per wall second.

Runs 150 and 250 agents for 400 s of simulated time on each built-in arena
with natural motion and with the Table II schedule, on one core, and prints
a Markdown table.  Target: >= 200x real time for 250 agents.

    .venv/bin/python bench/bench_simulator.py
"""
from __future__ import annotations

import os
import platform
import time

from swarm_topo_ros.defaults import TABLE_II_PHASES
from swarm_topo_ros.sim.arena import builtin_arena
from swarm_topo_ros.sim.run import simulate

DURATION = 400.0


def main() -> None:
    print(f"# simulator benchmark ({platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"{time.strftime('%Y-%m-%d')})")
    print("| arena | agents | motion | sim s | wall s | x real time | events | events / sim s |")
    print("|---|---|---|---|---|---|---|---|")
    for arena_name, agents, motion in [("d1", 150, "NM"), ("d2", 150, "NM"), ("d2", 150, "WF"),
                                       ("d3", 250, "NM"), ("d3", 250, "RW"), ("d3", 250, "Table II")]:
        arena = builtin_arena(arena_name)
        phases = TABLE_II_PHASES if motion == "Table II" else None
        best = None
        for rep in range(3):
            res = simulate(arena, agents, DURATION, None if phases else motion, phases=phases, seed=rep)
            if best is None or res.wall_time < best.wall_time:
                best = res
        n = len(best.events)
        print(f"| {arena_name} | {agents} | {motion} | {DURATION:.0f} | {best.wall_time:.2f} | "
              f"{DURATION / best.wall_time:.0f} | {n} | {n / DURATION:.0f} |")


if __name__ == "__main__":
    main()
