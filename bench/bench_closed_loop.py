"""Benchmark of the closed loop (``protocol.closed_loop.run_loop``): wall s per run and where it goes.

The adaptive controller on D3 with 250 agents for 800 s of sim time (issue 21's case: >= 100x real time
asked), after one warm-up run in the same process.  Each run's wall time is split into the estimates
(``pipeline.estimate_window``, both windows), the motion steps (``Swarm.step``), encounter detection
(``EncounterDetector.update``) and the rest (the controller, the event store, the map and its truth), by
timing those three calls; the timers cost a few microseconds a step.  Prints a Markdown table.  One core:

    taskset -c 0 .venv/bin/python bench/bench_closed_loop.py --seeds 0,2 --repeats 2
"""
from __future__ import annotations

import argparse
import functools
import time

from swarm_topo_ros.protocol.closed_loop import run_loop
from swarm_topo_ros.sim.arena import builtin_arena
from swarm_topo_ros.sim.encounters import EncounterDetector
from swarm_topo_ros.sim.motion import Swarm
from swarm_topo_ros.topology import pipeline

_SPENT = {"estimates": 0.0, "motion steps": 0.0, "encounter detection": 0.0}


def _timed(fn, stage: str):
    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        tic = time.perf_counter()
        try:
            return fn(*args, **kwargs)
        finally:
            _SPENT[stage] += time.perf_counter() - tic
    return wrapper


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--arena", default="d3")
    ap.add_argument("--agents", type=int, default=250)
    ap.add_argument("--seeds", default="0,2", help="comma-separated motion seeds")
    ap.add_argument("--repeats", type=int, default=2)
    args = ap.parse_args()
    pipeline.estimate_window = _timed(pipeline.estimate_window, "estimates")
    Swarm.step = _timed(Swarm.step, "motion steps")  # type: ignore[method-assign]
    EncounterDetector.update = _timed(EncounterDetector.update, "encounter detection")  # type: ignore[method-assign]
    arena = builtin_arena(args.arena)
    run_loop(arena, args.agents, controller="adaptive", seed=1)  # warm-up: imports, first calls
    print(f"# closed loop, adaptive, {args.arena}, {args.agents} agents ({time.strftime('%Y-%m-%d')})\n")
    print("| seed | wall s | x real time | estimates s | motion steps s | encounter detection s | other s | phases |")
    print("|---|---|---|---|---|---|---|---|")
    for seed in (int(s) for s in args.seeds.split(",")):
        for _ in range(args.repeats):
            for k in _SPENT:
                _SPENT[k] = 0.0
            tic = time.perf_counter()
            res = run_loop(arena, args.agents, controller="adaptive", seed=seed)
            wall = time.perf_counter() - tic
            other = wall - sum(_SPENT.values())
            print(f"| {seed} | {wall:.2f} | {res.sim_time / wall:.1f} | {_SPENT['estimates']:.2f} | "
                  f"{_SPENT['motion steps']:.2f} | {_SPENT['encounter detection']:.2f} | {other:.2f} | "
                  f"{len(res.phases)} |", flush=True)


if __name__ == "__main__":
    main()
