"""Accuracy sweep of the encounter-complex pipeline on the paper's cases (not a test).

Reproduces the P(correct) tables of docs/topology.md:

    .venv/bin/python bench/accuracy_sweep.py --table all      # every table
    .venv/bin/python bench/accuracy_sweep.py --table defaults # the shipped defaults only

Simulations are cached as .npz under $ACC_CACHE (default /tmp/acc_sweep_cache)
keyed by arena sizes, case, duration and seed, so re-runs only pay the
estimates.  At most 2 worker processes (the machine has 2 shared cores).
"""
from __future__ import annotations

import argparse
import dataclasses
import hashlib
import itertools
import os
import sys
import time
from multiprocessing import Pool
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from swarm_topo_ros.defaults import (
    ARENA_SIZES,
    PAPER_CASES,
    TABLE_II_AGENTS,
    TABLE_II_PHASES,
    TOPOLOGY,
    ArenaSizes,
    TopologyParams,
)
from swarm_topo_ros.events import Events
from swarm_topo_ros.sim.arena import builtin_arena
from swarm_topo_ros.sim.run import simulate
from swarm_topo_ros.topology.pipeline import estimate

CACHE = Path(os.environ.get("ACC_CACHE", "/tmp/acc_sweep_cache"))
WORKERS = 2


def _key(*parts) -> str:
    return hashlib.sha1(repr(parts).encode()).hexdigest()[:16]


def sim_events(arena: str, sizes: ArenaSizes, n_agents: int, duration: float, motion: str | None,
               seed: int, phases=None) -> Events:
    """Events of one simulation (cached on disk)."""
    CACHE.mkdir(parents=True, exist_ok=True)
    f = CACHE / f"{arena}_{_key(arena, sizes, n_agents, duration, motion, seed, phases)}.npz"
    if f.exists():
        z = np.load(f)
        return Events(t=z["t"], a=z["a"], b=z["b"])
    res = simulate(builtin_arena(arena, sizes), n_agents, duration, motion,
                   phases=list(phases) if phases else None, seed=seed)
    ev = res.events
    tmp = f.with_suffix(f".{os.getpid()}.tmp.npz")
    np.savez(tmp, t=ev.t, a=ev.a, b=ev.b)
    os.replace(tmp, f)  # atomic: a parallel reader never sees a partial file
    return ev


def case_events(case: int, sizes: ArenaSizes, seed: int, duration: float | None = None) -> Events:
    c = PAPER_CASES[case]
    return sim_events(c.arena, sizes, c.agents, duration or c.duration, c.motion, seed)


def table2_events(sizes: ArenaSizes, seed: int) -> Events:
    end = TABLE_II_PHASES[-1].t_end
    return sim_events("d3", sizes, TABLE_II_AGENTS, end, None, seed, tuple(TABLE_II_PHASES))


def _summary(est) -> dict:
    return dict(betti=est.betti, h0=est.barcode.h0, h1=est.barcode.h1, fend=est.filtration_end,
                cov=est.covering_radius, n_comp=getattr(est, "n_components_kept", None),
                frac=getattr(est, "component_fractions", None))


def _job(args):
    kind, case, sizes, seed, duration, params, t_end_rel = args
    if kind == "case":
        ev = case_events(case, sizes, seed, duration)
        t_end = duration or PAPER_CASES[case].duration
        truth = builtin_arena(PAPER_CASES[case].arena, sizes).truth(PAPER_CASES[case].motion)
        est = estimate(ev, params, t_end=t_end, seed=seed)
    else:  # Table II phase index `case`
        ev = table2_events(sizes, seed)
        ph = TABLE_II_PHASES[case]
        w = ph.t_end - ph.t_start
        p = dataclasses.replace(params, window=min(w, params.window) if params.window else w)
        truth = None
        est = estimate(ev, p, t_end=ph.t_end, seed=seed)
    out = _summary(est)
    out.update(kind=kind, case=case, seed=seed, truth=truth)
    return out


def run_jobs(jobs):
    if len(jobs) == 1:
        return [_job(jobs[0])]
    with Pool(WORKERS) as pool:
        return pool.map(_job, jobs, chunksize=1)


def accuracy(sizes: ArenaSizes, params: TopologyParams, seeds, cases=(1, 2, 3, 4), durations=None):
    """{case: (n_correct, n, list of betti)} for the paper's cases."""
    durations = durations or {}
    jobs = [("case", c, sizes, s, durations.get(c, PAPER_CASES[c].duration), params, None)
            for c in cases for s in seeds]
    res = run_jobs(jobs)
    out = {}
    for c in cases:
        rs = [r for r in res if r["case"] == c]
        ok = sum(tuple(r["betti"]) == tuple(r["truth"]) for r in rs)
        out[c] = (ok, len(rs), [tuple(r["betti"]) for r in rs])
    return out


def table2(sizes: ArenaSizes, params: TopologyParams, seeds):
    jobs = [("t2", k, sizes, s, None, params, None) for k in range(4) for s in seeds]
    res = run_jobs(jobs)
    return {TABLE_II_PHASES[k].name: [tuple(r["betti"]) for r in res if r["case"] == k] for k in range(4)}


def fmt_acc(acc) -> str:
    return " | ".join(f"{ok}/{n}" for ok, n, _ in acc.values())


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--table", default="defaults")
    ap.add_argument("--seeds", type=int, default=5)
    a = ap.parse_args(argv)
    seeds = range(a.seeds)
    tic = time.perf_counter()
    if a.table in ("defaults", "all"):
        acc = accuracy(ARENA_SIZES, TOPOLOGY, seeds)
        print("| case 1 | case 2 | case 3 | case 4 |")
        print("| " + fmt_acc(acc) + " |")
        for c, (ok, n, b) in acc.items():
            print(f"case {c}: {ok}/{n} {b}")
        t2 = table2(ARENA_SIZES, TOPOLOGY, seeds)
        for k, v in t2.items():
            print(f"Table II phase {k}: {v}")
    if a.table in ("before", "all"):
        # the defaults before docs/topology.md's sweep (commit 8de8c89)
        old = dataclasses.replace(TOPOLOGY, window=80.0, nu=1, n_landmarks=100, min_component_fraction=0.0,
                                  per_component=False)
        sizes = ArenaSizes(octagon_apothem=400.0, hole_apothem=120.0)
        acc = accuracy(sizes, old, seeds, durations={c: 100.0 for c in PAPER_CASES})
        print("before: | " + fmt_acc(acc) + " |")
        for c, (ok, n, b) in acc.items():
            print(f"case {c}: {ok}/{n} {b}")
    if a.table in ("grid", "all"):
        # window x nu x n_landmarks x fraction on the shipped arenas and durations (cases 1-4)
        for w, nu, nl, fr in itertools.product((20.0, 40.0, 80.0), (1, 2), (100, 200), (0.2, 0.25, 0.3)):
            p = dataclasses.replace(TOPOLOGY, window=w, nu=nu, n_landmarks=nl, min_persistence_fraction=fr)
            print(f"| {w:g} | {nu} | {nl} | {fr} | " + fmt_acc(accuracy(ARENA_SIZES, p, seeds)) + " |", flush=True)
    print(f"({time.perf_counter() - tic:.0f} s)")


if __name__ == "__main__":
    main()
