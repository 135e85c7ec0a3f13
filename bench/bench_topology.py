"""Benchmark of the topology pipeline: seconds per stage vs events and landmarks.

Event streams: the project simulator (``swarm_topo_ros.sim.run.simulate``,
arena d1, 300 agents, natural motion, 400 s: ~1e5 events) when it is
importable, else a numpy random walk of 300 agents in an 800 mm box with
events at distance < 25 mm.  For n events the LAST n events of the stream are
the window (a fixed window holding them: ``window_agent_events=None``), and
the n before them the disjoint window that confirms the result, as every
estimate does (``confirm s``: the second window's whole pipeline); the graph
distances are on the full graph of each window's events, witnesses are a
3000-event subsample (TopologyParams.n_events).  Prints a Markdown table.
Run it on one core for the per-estimate budget: ``taskset -c 0``.

    .venv/bin/python bench/bench_topology.py
"""
from __future__ import annotations

import dataclasses
import os
import platform
import resource
import subprocess
import sys
import time

import numpy as np

from swarm_topo_ros.defaults import TOPOLOGY
from swarm_topo_ros.events import Events
from swarm_topo_ros.topology.pipeline import estimate

SIZES = (3_000, 10_000, 30_000, 100_000)
LANDMARKS = (100, 200)
REPEATS = 3  # best of


def event_stream() -> tuple[Events, str]:
    """~1e5+ time-sorted events and a description of where they came from."""
    try:
        from swarm_topo_ros.sim.arena import builtin_arena
        from swarm_topo_ros.sim.run import simulate
    except ImportError:
        simulate = None
    if simulate is not None:
        duration = 400.0
        while True:
            res = simulate(builtin_arena("d1"), 300, duration, "NM", seed=0)
            if len(res.events) >= 2.2 * max(SIZES) or duration > 3000:
                return res.events.canonical(), f"simulate(d1, 300 agents, NM, {duration:.0f} s)"
            duration *= 1.5
    from swarm_topo_ros.topology.synthetic import random_walk_stream

    ev = random_walk_stream(n_agents=300, box=800.0, duration=800.0)
    return ev, "numpy random walk, 300 agents, 800 mm box, 800 s"


_FIRST = """
import time
from swarm_topo_ros.topology.pipeline import estimate
from swarm_topo_ros.topology.synthetic import random_walk_stream
ev = random_walk_stream(n_agents=300, box=800.0, duration=30.0)
tic = time.perf_counter()
estimate(ev)
print(time.perf_counter() - tic)
"""


def first_estimate_s() -> float:
    """Wall s of the first estimate in a new interpreter (after its imports), best of 3."""
    runs = [float(subprocess.run([sys.executable, "-c", _FIRST], check=True, capture_output=True, text=True)
                  .stdout.split()[-1]) for _ in range(3)]
    return min(runs)


def main() -> None:
    tic = time.perf_counter()
    stream, origin = event_stream()
    print(f"# topology benchmark ({platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"{time.strftime('%Y-%m-%d')})")
    print(f"stream: {origin}: {len(stream)} events ({time.perf_counter() - tic:.1f} s to generate)\n")
    print(f"first estimate in a fresh process: {first_estimate_s():.2f} s after the imports "
          "(numba's first call, the machine code cached)\n")
    print("| events | landmarks | graph s | maxmin s | witness s | persistence s | confirm s | total s | betti | "
          "verdict |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    estimate(stream.take(np.arange(0, 500)), TOPOLOGY, seed=0)  # warm up the first-call costs
    for n in SIZES:
        if 2 * n + n // 5 > len(stream):
            continue
        # the window, the confirming window before it, and a margin (the event rate varies)
        ev = stream.take(np.arange(max(0, len(stream) - 2 * n - n // 5), len(stream)))
        t_end = float(ev.t[-1])
        window = t_end - float(ev.t[-n])
        for n_l in LANDMARKS:
            p = dataclasses.replace(TOPOLOGY, n_landmarks=n_l, window=window, window_agent_events=None)
            best = None
            for r in range(REPEATS):
                t0 = time.perf_counter()
                est = estimate(ev, p, t_end=t_end, seed=r)
                total = time.perf_counter() - t0
                if best is None or total < best[0]:
                    best = (total, est)
            total, est = best
            tm = est.timings
            print(f"| {est.n_events_window} | {n_l} | {tm['graph']:.3f} | {tm['maxmin']:.3f} | {tm['witness']:.3f} | "
                  f"{tm['persistence']:.3f} | {tm.get('confirm', 0.0):.3f} | {total:.3f} | {est.betti} | "
                  f"{est.verdict} |")
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"\npeak RSS of the whole run: {rss:.0f} MB")


if __name__ == "__main__":
    main()
