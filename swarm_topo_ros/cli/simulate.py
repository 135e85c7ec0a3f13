"""``swarm-topo simulate``: run the swarm alone and write its events, summary and trajectories."""
from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

from swarm_topo_ros.cli import validate as v
from swarm_topo_ros.cli.common import add_arena_arg, add_seed_arg, arena_from_args
from swarm_topo_ros.defaults import ENCOUNTER, INIT, MOTION, MOTION_TAU_EXIT
from swarm_topo_ros.jsonio import write_json


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("simulate", help="simulate the swarm (no ROS) and write events.csv",
                       description="Simulate the cockroach swarm and write DIR/events.csv (t in s, observer, "
                                   "observed), DIR/summary.json and DIR/trajectories.png.",
                       formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    add_arena_arg(p)
    p.add_argument("--agents", type=v.agent_count, default=150, help="number of agents, >= 2")
    p.add_argument("--duration", type=v.sim_duration, default=100.0,
                   help="simulated time, s (at least one --dt)")
    p.add_argument("--motion", choices=sorted(MOTION_TAU_EXIT), default="NM",
                   help="NM: natural motion (tau_exit 7.69 s), WF: pure wall following (inf), "
                        "RW: pure random walk (0)")
    p.add_argument("--init", choices=["cluster", "uniform"], default=INIT.mode,
                   help="agents start in a cluster (paper) or uniformly")
    p.add_argument("--threshold", type=v.positive_finite_float, default=ENCOUNTER.threshold,
                   help="encounter threshold T_e, mm")
    p.add_argument("--rearm", type=v.nonnegative_finite_float, default=ENCOUNTER.rearm,
                   help="re-arm time, s: a pair meets again only after this long apart")
    p.add_argument("--dt", type=v.positive_finite_float, default=MOTION.dt, help="time step, s")
    add_seed_arg(p)
    p.add_argument("--out", required=True, type=Path, help="output directory")
    p.set_defaults(func=run)
    v.add_check(p, lambda args: v.check_at_least_one_step(args.duration, args.dt))
    v.add_check(p, _check_threshold)


def _check_threshold(args: argparse.Namespace) -> None:
    """The encounter threshold must be below the arena's diameter (a bad arena is reported by ``run``)."""
    from swarm_topo_ros.sim.arena import ArenaError, load_arena

    try:
        diameter = load_arena(args.arena).diameter
    except ArenaError:
        return
    v.check_threshold_fits(args.threshold, diameter)


def run(args: argparse.Namespace) -> int:
    from swarm_topo_ros.sim.run import simulate
    from swarm_topo_ros.sim.trajectory_plot import plot_trajectories

    arena = arena_from_args(args)
    params = dataclasses.replace(MOTION, dt=args.dt)
    enc = dataclasses.replace(ENCOUNTER, threshold=args.threshold, rearm=args.rearm)
    init = dataclasses.replace(INIT, mode=args.init)
    res = simulate(arena, args.agents, args.duration, args.motion, seed=args.seed, params=params,
                   encounter=enc, init=init, record_every=0.5)
    args.out.mkdir(parents=True, exist_ok=True)
    res.events.to_csv(args.out / "events.csv")
    plot_trajectories(args.out / "trajectories.png", arena, res.times, res.frames, res.event_xy,
                      title=f"{arena.name} {args.motion} {args.agents} agents")
    summary = {
        "arena": arena.source, "agents": args.agents, "duration_s": args.duration, "motion": args.motion,
        "tau_exit_s": MOTION_TAU_EXIT[args.motion], "seed": args.seed, "init": args.init,
        "motion_params": dataclasses.asdict(params), "encounter_params": dataclasses.asdict(enc),
        "n_events": len(res.events), "events_per_s": len(res.events) / args.duration,
        "wall_time_s": res.wall_time, "realtime_factor": args.duration / max(res.wall_time, 1e-9),
        "truth_interior": arena.truth_interior(), "truth_boundary": arena.truth_boundary(),
    }
    write_json(args.out / "summary.json", summary)
    print(f"{arena.name}: {args.agents} agents, {args.motion}, {args.duration:g} s simulated in "
          f"{res.wall_time:.2f} s wall ({summary['realtime_factor']:.0f}x real time): "
          f"{len(res.events)} encounter events -> {args.out}/events.csv")
    return 0
