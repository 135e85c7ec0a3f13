"""``swarm-topo case N``: one of the paper's cases 1-4 (Sec. V.A), offline."""
from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

from swarm_topo_ros.cli import validate as v
from swarm_topo_ros.cli.common import add_seed_arg, add_topology_args, run_pipeline, topology_params
from swarm_topo_ros.defaults import INIT, MOTION, PAPER_CASES
from swarm_topo_ros.sim.arena import builtin_arena


def add_parser(sub: argparse._SubParsersAction) -> None:
    lines = "; ".join(f"{c.number}: {c.arena} {c.motion}, {c.agents} agents, {c.duration:g} s, paper "
                      f"beta = {c.paper_betti}" for c in PAPER_CASES.values())
    p = sub.add_parser("case", help="run one of the paper's cases 1-4 offline",
                       description=f"Simulate a case of the paper's Sec. V.A and estimate its topology ({lines}).",
                       formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("number", type=int, choices=sorted(PAPER_CASES), help="case number")
    p.add_argument("--agents", type=v.agent_count, default=None, help="override the number of agents (>= 2)")
    p.add_argument("--duration", type=v.sim_duration, default=None,
                   help="override the simulated time, s")
    add_topology_args(p)
    add_seed_arg(p)
    p.add_argument("--out", required=True, type=Path, help="output directory")
    p.set_defaults(func=run)
    v.add_check(p, lambda args: v.check_at_least_one_step(args.duration, MOTION.dt))


def run(args: argparse.Namespace) -> int:
    from swarm_topo_ros.sim.run import simulate

    case = PAPER_CASES[args.number]
    agents = args.agents or case.agents
    duration = args.duration or case.duration
    arena = builtin_arena(case.arena)
    sim = simulate(arena, agents, duration, case.motion, seed=args.seed, init=INIT, record_every=0.5)
    extra = {"case": case.number, "arena": arena.source, "motion": case.motion, "agents": agents,
             "duration_s": duration, "paper_betti": list(case.paper_betti), "sim_wall_time_s": sim.wall_time,
             "init": dataclasses.asdict(INIT)}
    print(f"case {case.number}: {arena.name}, {case.motion}, {agents} agents, {duration:g} s "
          f"(paper: beta = {case.paper_betti})")
    summary = run_pipeline(sim.events, arena, case.motion, topology_params(args), duration, args.seed,
                           args.out, extra, sim)
    return 0 if summary["correct"] else 1
