"""Collect per-estimate persistence features for choosing a significance rule (not a test).

For every run (a generated arena under RW from a uniform start at d2's agent
density, or one of the paper's cases 1-4, or the phases of Table II) it
simulates once, estimates at a few window ends, and writes one JSON line per
estimate with what a rule may use, next to the explored-region truth:

- per component of the landmark complex: filtration end (s), the H1 bar
  lengths and the finite H0 bar lengths (s, longest first), the covering
  radius of its witnesses (s);
- the median time between consecutive events of one agent in the window,
  tau_e (s): the grain of the event metric;
- the estimate's Betti numbers and verdict at the settings of the run, events
  in the window; the same for the disjoint window before (``prev``), on which
  the pipeline confirms.

``bench/significance_rules.py`` evaluates candidate rules on these lines.

    .venv/bin/python bench/significance_features.py --first-arena 0 --arenas 200 --out /tmp/sig/tune.jsonl
    .venv/bin/python bench/significance_features.py --first-arena 1000 --arenas 120 --out /tmp/sig/held.jsonl
    .venv/bin/python bench/significance_features.py --cases --seeds 20-39 --out /tmp/sig/cases.jsonl

Generator seeds below 1000 are for tuning; seeds from 1000 up are held out.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from swarm_topo_ros import defaults
from swarm_topo_ros.defaults import INIT, TOPOLOGY
from swarm_topo_ros.sim.arena import builtin_arena
from swarm_topo_ros.sim.explored import explored_truth
from swarm_topo_ros.sim.run import simulate
from swarm_topo_ros.topology.event_graph import build_event_graph
from swarm_topo_ros.topology.persistence import component_persistence, landmark_components
from swarm_topo_ros.topology.pipeline import estimate


def _lengths(iv: np.ndarray, finite: bool) -> list[float]:
    iv = iv[np.isfinite(iv[:, 1])] if finite else iv
    return sorted((iv[:, 1] - iv[:, 0]).tolist(), reverse=True)[:30]


def features(est, events) -> dict:
    """Rule inputs of one estimate (see the module docstring)."""
    k, lab = landmark_components(est.edges)
    wd = est.witness_distances
    comps = []
    if wd is not None and wd.size:
        nearest = np.argmin(wd, axis=0)
        mind = wd.min(axis=0)
    for c, bc in enumerate(component_persistence(est.edges)):
        cov = float(mind[lab[nearest] == c].max()) if wd is not None and wd.size and np.any(lab[nearest] == c) else 0.0
        comps.append({"n_l": int(np.sum(lab == c)), "end": bc.filtration_end, "cov": cov,
                      "h1": _lengths(bc.h1, False), "h0": _lengths(bc.h0, True)})
    win = events.in_window(*est.window)
    g = build_event_graph(win)
    w = g.adjacency.data
    return {"comps": comps, "tau_e": float(np.median(w)) if w.size else 0.0,
            "n_win": est.n_events_window, "n_kept": est.n_events_kept, "cov": est.covering_radius,
            "betti": list(est.betti), "window": list(est.window),
            "n_agents_seen": win.n_agents_seen if len(win) else 0}


def run_spec(spec: dict) -> list[dict]:
    from swarm_topo_ros.sim.arena_generator import generate_arena

    if spec["kind"] == "generated":
        arena = generate_arena(spec["arena_seed"], holes=spec["holes"])
        agents = int(round(spec["density"] * arena.geometry.area))
        init = dataclasses.replace(INIT, mode="uniform")
        phases = [defaults.Phase("-", "RW", 0.0, spec["duration"])]
    elif spec["kind"] == "case":
        case = defaults.PAPER_CASES[spec["case"]]
        arena = builtin_arena(case.arena)
        agents, init = case.agents, INIT
        phases = [defaults.Phase("-", case.motion, 0.0, case.duration)]
    else:  # Table II
        arena = builtin_arena("d3")
        agents, init = defaults.TABLE_II_AGENTS, INIT
        phases = list(defaults.TABLE_II_PHASES)
    seed = spec["seed"]
    tic = time.perf_counter()
    sim = simulate(arena, agents, phases[-1].t_end, None, phases=phases, seed=seed, init=init,
                   record_every=defaults.EXPLORED.sample_period)
    sim_s = time.perf_counter() - tic
    out = []
    for ph in phases:
        ends = spec.get("times") or [ph.t_end]
        for t in ends:
            if not ph.t_start < t <= ph.t_end:
                continue
            for nl in spec["n_landmarks"]:
                win = min(spec["window"], t - ph.t_start)
                p = dataclasses.replace(TOPOLOGY, **{**spec.get("set", {}), "window": win, "n_landmarks": nl})
                tic = time.perf_counter()
                est = estimate(sim.events, p, t_end=t, seed=seed, t_min=ph.t_start, motion=ph.motion)
                est_s = time.perf_counter() - tic
                ex = explored_truth(arena, sim.times, sim.frames, ph.motion, est.window)
                prev = None
                if est.previous is not None:  # the disjoint window before, as the pipeline confirmed on it
                    pex = explored_truth(arena, sim.times, sim.frames, ph.motion, est.previous.window)
                    prev = {"explored": list(pex.betti), "b1_range": list(pex.b1_range),
                            **features(est.previous, sim.events)}
                out.append({"prev": prev, **{k: v for k, v in spec.items() if k not in ("times",)}, "t": t,
                            "phase": ph.name, "motion": ph.motion, "nl": nl, "agents": agents,
                            "arena": arena.source, "area_mm2": arena.geometry.area, "truth": list(arena.truth(ph.motion)),
                            "explored": list(ex.betti), "b1_range": list(ex.b1_range),
                            "explored_fraction": ex.explored_fraction, "verdict": est.verdict,
                            "confidence": est.confidence, "sim_s": sim_s, "est_s": est_s, **features(est, sim.events)})
    return out


def _seed_range(text: str) -> list[int]:
    a, _, b = text.partition("-")
    return list(range(int(a), int(b) + 1)) if b else [int(a)]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--first-arena", type=int, default=0)
    ap.add_argument("--arenas", type=int, default=0, help="generated arenas (RW, uniform start, d2 density)")
    ap.add_argument("--holes", default="0,1,2,3", help="holes, cycled over the arena seeds")
    ap.add_argument("--duration", type=float, default=120.0, help="s, generated runs")
    ap.add_argument("--times", default="40,80,120", help="window ends, s, generated runs")
    ap.add_argument("--cases", action="store_true", help="also the paper's cases 1-4 and Table II")
    ap.add_argument("--seeds", default="0-19", help="seeds of the cases and Table II, e.g. 20-39")
    ap.add_argument("--window", type=float, default=TOPOLOGY.window, help="s")
    ap.add_argument("--n-landmarks", default=str(TOPOLOGY.n_landmarks), help="comma list")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="override a TopologyParams field (number, true/false or 'none'), e.g. window_agent_events=8")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", type=Path, required=True)
    a = ap.parse_args()
    holes = [int(x) for x in a.holes.split(",")]
    nls = [int(x) for x in a.n_landmarks.split(",")]
    sets = {}
    for kv in a.set:
        k, _, v = kv.partition("=")
        low = v.lower()
        sets[k] = (None if low == "none" else low == "true" if low in ("true", "false")
                   else int(v) if v.lstrip("-").isdigit() else float(v))
    d2 = builtin_arena("d2")
    density = defaults.PAPER_CASES[2].agents / d2.geometry.area
    specs = [{"kind": "generated", "arena_seed": s, "holes": holes[s % len(holes)], "seed": s, "density": density,
              "duration": a.duration, "times": [float(x) for x in a.times.split(",")], "window": a.window,
              "n_landmarks": nls, "set": sets} for s in range(a.first_arena, a.first_arena + a.arenas)]
    if a.cases:
        for s in _seed_range(a.seeds):
            for c in defaults.PAPER_CASES:
                specs.append({"kind": "case", "case": c, "seed": s, "times": [150.0, 300.0], "window": a.window,
                              "n_landmarks": nls, "set": sets})
            specs.append({"kind": "table2", "seed": s, "window": a.window, "n_landmarks": nls, "set": sets})
    a.out.parent.mkdir(parents=True, exist_ok=True)
    tic = time.perf_counter()
    n = 0
    with a.out.open("w") as fh, ProcessPoolExecutor(a.workers) as ex:
        for recs in ex.map(run_spec, specs):
            for r in recs:
                fh.write(json.dumps(r) + "\n")
                n += 1
            fh.flush()
    print(f"{n} estimates from {len(specs)} runs in {time.perf_counter() - tic:.0f} s -> {a.out}")


if __name__ == "__main__":
    main()
