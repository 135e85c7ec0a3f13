"""Helpers shared by the subcommands: common options, the topology pipeline's options, bad input, one estimate's output.

No ``cli/<command>.py`` imports another command module: what two commands
share lives here (JSON output: :mod:`swarm_topo_ros.jsonio`).
"""
from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, NoReturn

from swarm_topo_ros.cli import validate as v
from swarm_topo_ros.defaults import TOPOLOGY, TopologyParams
from swarm_topo_ros.jsonio import write_json
from swarm_topo_ros.sim.arena import Arena, ArenaError, load_arena
from swarm_topo_ros.topology.estimate_plan import walk_metric_motions_from

if TYPE_CHECKING:
    from swarm_topo_ros.events import Events


def add_arena_arg(p: argparse.ArgumentParser, default: str = "d1") -> None:
    p.add_argument("--arena", default=default, metavar="{d1,d2,d3,FILE}",
                   help="built-in arena d1 (octagon), d2 (octagon with a hole), d3 (two octagons "
                        "joined by a passage, one with a hole) or a GeoJSON/WKT file in mm "
                        f"(default {default})")


def add_seed_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument("--seed", type=v.nonnegative_int, default=0,
                   help="random seed, >= 0: same seed, same run (default 0)")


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
    p.add_argument("--walk-metric-motions", type=_walk_motions, default=TOPOLOGY.walk_metric_motions,
                   metavar="MOTIONS",
                   help=f"comma-separated motions whose windows use the walk metric (default "
                        f"{','.join(TOPOLOGY.walk_metric_motions) or 'none'}); '' = the paper's time metric "
                        "everywhere")
    v.add_check(p, lambda args: v.check_events_vs_landmarks(args.n_events, args.n_landmarks))


def _walk_motions(text: str) -> tuple[str, ...]:
    try:
        return walk_metric_motions_from(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def topology_params(args: argparse.Namespace) -> TopologyParams:
    """The pipeline parameters of :func:`add_topology_args`' options (``--window 0`` = all events)."""
    window = None if not args.window else float(args.window)
    return dataclasses.replace(TOPOLOGY, n_events=args.n_events, n_landmarks=args.n_landmarks, nu=args.nu,
                               window=window, walk_metric_motions=tuple(args.walk_metric_motions))


def bad_input(message: str) -> NoReturn:
    """Exit with code 2 and one line ``swarm-topo: MESSAGE`` on stderr (a bad file or bag given by the user)."""
    print(f"swarm-topo: {message}", file=sys.stderr)
    raise SystemExit(2)


def warn_short_bag(short) -> None:
    """Warn (stderr) that a bag lacks tags its own last status counts
    (a :class:`~swarm_topo_ros.bag.coverage.Shortfall` with ``missing`` > 0)."""
    print(f"warning: {short.describe()}; what is computed from it lacks those tags", file=sys.stderr)


def arena_from_args(args: argparse.Namespace) -> Arena:
    """The arena of ``--arena``; exits with the file and the cause on a bad one."""
    try:
        return load_arena(args.arena)
    except ArenaError as exc:
        raise SystemExit(f"swarm-topo: {exc}") from None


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
    """The output of ``estimate`` and ``case``: estimate, print the result next to the truth, write
    ``out/summary.json`` and figures (the estimate itself is :func:`swarm_topo_ros.topology.pipeline.estimate`)."""
    from swarm_topo_ros.topology.agent_groups import run_labels
    from swarm_topo_ros.topology.pipeline import estimate
    from swarm_topo_ros.topology.plots import plot_estimate

    out.mkdir(parents=True, exist_ok=True)
    tic = time.perf_counter()
    end = t_end if t_end is not None else (float(events.t.max()) if len(events) else 0.0)
    est = estimate(events, params, t_end=t_end, seed=seed, motion=motion, agent_labels=run_labels(events, end))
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
