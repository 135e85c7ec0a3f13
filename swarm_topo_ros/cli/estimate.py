"""``swarm-topo estimate``: the topology pipeline on a simulated run or on recorded events."""
from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

from swarm_topo_ros.cli import validate as v
from swarm_topo_ros.cli.common import add_seed_arg, add_topology_args, run_pipeline, topology_params
from swarm_topo_ros.defaults import INIT, MOTION_TAU_EXIT
from swarm_topo_ros.events import Events
from swarm_topo_ros.sim.arena import ArenaError, load_arena
from swarm_topo_ros.timebase import TIME_TOL


def add_parser(sub: argparse._SubParsersAction) -> None:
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
    p.add_argument("--duration", type=v.sim_duration, default=100.0, help="simulated time, s (default 100)")
    p.add_argument("--t-end", type=v.sim_duration, default=None,
                   help="end of the window, s; not beyond --duration when simulating (default: end of the run)")
    p.add_argument("--init", choices=["cluster", "uniform"], default=INIT.mode, help="initial placement")
    add_topology_args(p)
    add_seed_arg(p)
    p.add_argument("--out", required=True, type=Path, help="output directory")
    p.set_defaults(func=run_estimate)
    v.add_check(p, _check_estimate)


def _check_estimate(args: argparse.Namespace) -> None:
    """Cross-option checks of ``estimate`` (a simulated run: at least one step, --t-end within it)."""
    from swarm_topo_ros.defaults import MOTION

    if args.events is None:
        v.check_at_least_one_step(args.duration, MOTION.dt)
        if args.t_end is not None and args.t_end > args.duration + TIME_TOL:
            raise v.OptionConflict(f"argument --t-end: {args.t_end:g} s is beyond --duration {args.duration:g} s "
                                   "(the end of the simulated run)")


def run_estimate(args: argparse.Namespace) -> int:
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
        assert arena is not None  # no events file: an arena was loaded above
        sim = simulate(arena, args.agents, args.duration, args.motion, seed=args.seed,
                       init=dataclasses.replace(INIT, mode=args.init), record_every=0.5)
        events = sim.events
        extra = {"arena": arena.source, "motion": args.motion, "agents": args.agents,
                 "duration_s": args.duration, "sim_wall_time_s": sim.wall_time}
    t_end = args.t_end if args.t_end is not None else (None if args.events is not None else args.duration)
    run_pipeline(events, arena, args.motion, params, t_end, args.seed, args.out, extra, sim)
    return 0
