"""``swarm-topo estimate``: the topology pipeline on a simulated run or on recorded events."""
from __future__ import annotations

import argparse
import dataclasses
import time
from pathlib import Path

from swarm_topo_ros.cli import validate as v
from swarm_topo_ros.cli.common import add_seed_arg, write_json
from swarm_topo_ros.defaults import INIT, MOTION_TAU_EXIT, TOPOLOGY, TopologyParams
from swarm_topo_ros.events import Events
from swarm_topo_ros.sim.arena import Arena, ArenaError, load_arena


def add_topology_args(p: argparse.ArgumentParser) -> None:
    """Options of the encounter-complex pipeline (defaults from defaults.TOPOLOGY), checked before any work:
    n-events >= n-landmarks >= 2 (the landmarks are chosen among the witnesses), window 0 or > 0 s."""
    p.add_argument("--n-events", type=v.min_int(2), default=TOPOLOGY.n_events,
                   help=f"events subsampled from the window as witnesses, >= --n-landmarks (paper: 3000; "
                        f"default {TOPOLOGY.n_events})")
    p.add_argument("--n-landmarks", type=v.min_int(2), default=TOPOLOGY.n_landmarks,
                   help=f"landmarks chosen by maxmin, >= 2 (paper: 100; default {TOPOLOGY.n_landmarks})")
    p.add_argument("--nu", type=int, choices=[0, 1, 2], default=TOPOLOGY.nu,
                   help=f"lazy witness parameter (default {TOPOLOGY.nu})")
    p.add_argument("--window", type=v.window_seconds, default=TOPOLOGY.window,
                   help=f"time window, s: only events of the last WINDOW s before the estimate "
                        f"(default {TOPOLOGY.window}); 0 = all events")
    v.add_check(p, lambda args: v.check_events_vs_landmarks(args.n_events, args.n_landmarks))


def topology_params(args) -> TopologyParams:
    window = None if not args.window else float(args.window)
    return dataclasses.replace(TOPOLOGY, n_events=args.n_events, n_landmarks=args.n_landmarks, nu=args.nu,
                               window=window)


def add_parser(sub) -> None:
    p = sub.add_parser("estimate", help="estimate the topology of an arena from encounter events",
                       description="Run the encounter-complex pipeline (event graph -> maxmin landmarks -> lazy "
                                   "witness complex -> persistence) on a fresh simulation of ARENA or on recorded "
                                   "events (--events), print the persistent Betti numbers next to the truth and "
                                   "write DIR/summary.json and figures.")
    p.add_argument("--arena", default=None, metavar="{d1,d2,d3,FILE}",
                   help="built-in arena or GeoJSON/WKT file (mm) to simulate (default d1); with --events "
                        "it is only used to report the truth")
    p.add_argument("--events", type=Path, default=None,
                   help="events CSV (t,observer,observed; as written by 'simulate') instead of a simulation")
    p.add_argument("--motion", choices=sorted(MOTION_TAU_EXIT), default="NM",
                   help="NM (tau_exit 7.69 s), WF (inf) or RW (0); also decides the truth: WF maps the boundary")
    p.add_argument("--agents", type=v.agent_count, default=150, help="number of agents, >= 2 (default 150)")
    p.add_argument("--duration", type=v.positive_finite_float, default=100.0, help="simulated time, s (default 100)")
    p.add_argument("--t-end", type=v.positive_finite_float, default=None,
                   help="end of the window, s; not beyond --duration when simulating (default: end of the run)")
    p.add_argument("--init", choices=["cluster", "uniform"], default=INIT.mode, help="initial placement")
    add_topology_args(p)
    add_seed_arg(p)
    p.add_argument("--out", required=True, type=Path, help="output directory")
    p.set_defaults(func=run_estimate)
    v.add_check(p, _check_estimate)


def _check_estimate(args) -> None:
    """Cross-option checks of ``estimate`` (a simulated run: at least one step, --t-end within it)."""
    from swarm_topo_ros.defaults import MOTION

    if args.events is None:
        v.check_at_least_one_step(args.duration, MOTION.dt)
        if args.t_end is not None and args.t_end > args.duration + 1e-9:
            raise v.OptionConflict(f"argument --t-end: {args.t_end:g} s is beyond --duration {args.duration:g} s "
                                   "(the end of the simulated run)")


def result_line(est, explored, truth) -> str:
    """One line: the estimate, its verdict and confidence, and how it compares with the truths."""
    why = f" ({'; '.join(est.reasons)})" if est.reasons else ""
    line = f"betti {tuple(est.betti)} ({est.description}), {est.verdict} {est.confidence:.2f}{why}"
    if explored is not None:
        lo, hi = explored.b1_range
        rng = f"{explored.betti}" if lo == hi else f"({explored.betti[0]}, {lo}..{hi})"
        line += f"; explored {rng} {'correct' if explored.matches(est.betti) else 'WRONG'}"
    if truth is not None:
        line += f"; whole arena {tuple(truth)}"
    return line


def run_pipeline(events: Events, arena: Arena | None, motion: str, params: TopologyParams, t_end: float | None,
                 seed: int, out: Path, extra: dict, sim=None) -> dict:
    """Estimate, print the result next to the truth, write summary.json and figures into ``out``."""
    from swarm_topo_ros.topology.pipeline import estimate
    from swarm_topo_ros.topology.plots import plot_estimate

    out.mkdir(parents=True, exist_ok=True)
    tic = time.perf_counter()
    est = estimate(events, params, t_end=t_end, seed=seed, motion=motion)
    wall = time.perf_counter() - tic
    truth = list(arena.truth(motion)) if arena is not None else None
    plot_estimate(est, out / "topology.png")
    if sim is not None and arena is not None:
        from swarm_topo_ros.sim.trajectory_plot import plot_trajectories
        plot_trajectories(out / "trajectories.png", arena, sim.times, sim.frames, sim.event_xy,
                          title=f"{arena.name} {motion}")
    explored = None
    if sim is not None and arena is not None and sim.frames.size:
        from swarm_topo_ros.sim.explored import explored_truth
        explored = explored_truth(arena, sim.times, sim.frames, motion, est.window)
    d = est.to_dict()
    summary = {
        **extra,
        "betti": list(est.betti),
        "verdict": est.verdict,
        "confidence": est.confidence,
        "reasons": list(est.reasons),
        "truth": truth,
        "explored_truth": None if explored is None else list(explored.betti),
        "explored": None if explored is None else explored.to_dict(),
        # correct: against what the swarm explored in the window (None without positions)
        "correct": None if explored is None else explored.matches(est.betti),
        "correct_vs_whole_arena": (list(est.betti) == truth) if truth is not None else None,
        "description": est.description,
        "intervals": {"0": d["barcode"]["h0"], "1": d["barcode"]["h1"]},
        "threshold": d["threshold"], "filtration_end": d["filtration_end"],
        "covering_radius": d["covering_radius"], "window": d["window"],
        "previous_window": d["previous_window"], "previous_betti": d["previous_betti"],
        "n_events_total": len(events), "n_events_window": est.n_events_window,
        "n_events_used": est.n_events_used, "n_landmarks": est.n_landmarks,
        "parameters": dataclasses.asdict(params), "seed": seed,
        "timings": {**est.timings, "estimate_total": wall},
    }
    write_json(out / "summary.json", summary)
    print(result_line(est, explored, truth) + f"   [{est.n_events_window} events in window "
          f"{est.window[0]:.0f}-{est.window[1]:.0f} s, {est.n_landmarks} landmarks, {wall:.2f} s] -> {out}")
    return summary


def run_estimate(args) -> int:
    from swarm_topo_ros.sim.run import simulate

    params = topology_params(args)
    sim = None
    arena = None
    try:
        if args.arena is not None:
            arena = load_arena(args.arena)
        elif args.events is None:
            arena = load_arena("d1")
    except ArenaError as exc:
        raise SystemExit(f"swarm-topo: {exc}") from None
    if args.events is not None:
        try:
            events = Events.from_csv(args.events)
        except ValueError as exc:
            raise SystemExit(f"swarm-topo: {exc}") from None
        extra = {"events_file": str(args.events), "motion": args.motion,
                 "arena": arena.source if arena else None}
    else:
        sim = simulate(arena, args.agents, args.duration, args.motion, seed=args.seed,
                       init=dataclasses.replace(INIT, mode=args.init), record_every=0.5)
        events = sim.events
        extra = {"arena": arena.source, "motion": args.motion, "agents": args.agents,
                 "duration_s": args.duration, "sim_wall_time_s": sim.wall_time}
    t_end = args.t_end if args.t_end is not None else (None if args.events is not None else args.duration)
    run_pipeline(events, arena, args.motion, params, t_end, args.seed, args.out, extra, sim)
    return 0
