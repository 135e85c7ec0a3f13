"""``swarm-topo study``: P(correct Betti numbers) over many seeds, swept parameters, plots."""
from __future__ import annotations

import argparse
import json
import os
import shlex
import sys
from pathlib import Path

from swarm_topo_ros.cli import validate as v
from swarm_topo_ros.defaults import ARENA_GENERATOR, EXPLORED, MOTION_TAU_EXIT

#: ``--scenario`` of the map-level study (:mod:`swarm_topo_ros.study.map_study`).
MAP_SCENARIO = "generated-map"
AXIS_OPTIONS = {"agents": "--agents", "n_events": "--n-events", "n_landmarks": "--n-landmarks",
                "nu": "--nu", "window": "--window"}


def _scenario_list(text: str) -> list[str]:
    from swarm_topo_ros.study.scenarios import SCENARIO_NAMES

    names: list[str] = []
    for x in text.split(","):
        x = x.strip().lower()
        if x == "all":
            names.extend(SCENARIO_NAMES)
        elif x in SCENARIO_NAMES or x in ("generated", MAP_SCENARIO):
            names.append(x)
        elif x:
            raise argparse.ArgumentTypeError(f"unknown scenario {x!r} (choose from {', '.join(SCENARIO_NAMES)}, all, "
                                             f"generated, {MAP_SCENARIO})")
    if MAP_SCENARIO in names and len(names) > 1:
        raise argparse.ArgumentTypeError(f"{MAP_SCENARIO} is a study of whole runs: give it alone")
    return list(dict.fromkeys(names))


def _argv_after_study() -> list[str]:
    argv = sys.argv[1:]
    return argv[1:] if argv[:1] == ["study"] else argv


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "study", help="accuracy study: P(correct Betti numbers) over seeds and parameters",
        description="Simulate many seeds in parallel processes (or on a Dask cluster) and tabulate P(correct "
                    "Betti numbers), with Wilson 95% intervals, against the number of agents, n_E, n_l, nu and "
                    "the time window; correct = equal to the truth from the arena geometry (boundary for WF, "
                    "region otherwise). A list of one value sets the base; two or more values sweep that axis "
                    "with the others at the base (defaults from swarm_topo_ros.defaults). Writes DIR/results.json, "
                    "DIR/tables.md and DIR/p_correct_<axis>.png and prints the tables.")
    p.add_argument("--scenario", type=_scenario_list, default=None,
                   help="comma list of case1..case4 (the paper's cases), switching (Table II on d3: one estimate "
                        "per phase, window clipped to the phase start), all (the five of them; default, unless "
                        "--arena) or generated (--arenas random arenas of 'swarm-topo arena generate', one "
                        "scenario each, under --motion from a uniform start, agents at the paper's density: "
                        f"{ARENA_GENERATOR.density_reference_agents} on {ARENA_GENERATOR.density_reference_arena}'s "
                        f"area) or {MAP_SCENARIO} (alone: whole adaptive runs from a clustered start on --arenas "
                        "generated arenas of 1-3 rooms and 0-3 holes of at least --min-hole (default 250 mm), up to "
                        "--duration (default 900) s, the final map judged claim by claim against the rooms the "
                        "swarm covered)")
    p.add_argument("--arena", default=None, metavar="{d1,d2,d3,FILE}",
                   help="also (or only) study this arena (built-in or GeoJSON/WKT file, mm) under --motion")
    p.add_argument("--motion", choices=sorted(MOTION_TAU_EXIT), default=None,
                   help="motion of --arena (default NM) and of the generated arenas (default RW)")
    gen = ARENA_GENERATOR
    p.add_argument("--arenas", type=v.positive_int, default=20,
                   help="--scenario generated: number of generated arenas, >= 1 (default 20)")
    p.add_argument("--first-arena", type=v.nonnegative_int, default=0,
                   help=f"--scenario generated: generator seeds are FIRST..FIRST+ARENAS-1 (default 0); seeds below "
                        f"{gen.heldout_first_seed} are for tuning, seeds from {gen.heldout_first_seed} up are held "
                        "out for reporting")
    p.add_argument("--holes", type=v.int_list(0, gen.max_holes), default=[0, 1, 2, 3],
                   help=f"--scenario generated: hole counts (0..{gen.max_holes}), comma list cycled over the "
                        "arenas: seed K gets HOLES[K mod len] (default 0,1,2,3)")
    p.add_argument("--arena-size", type=v.positive_finite_float, default=None, metavar="MM",
                   help=f"--scenario generated: largest extent of every arena, mm ({gen.size_min:g}..{gen.size_max:g}; "
                        "default: random per arena)")
    p.add_argument("--min-hole", type=v.min_hole, default=None, metavar="MM",
                   help=f"--scenario generated: smallest hole width of every arena, mm (default "
                        f"{gen.hole_min_size:g}; {EXPLORED.unambiguous_factor * EXPLORED.resolved_hole_diameter:g} = "
                        f"{EXPLORED.unambiguous_factor:g} x the resolution: the unambiguous arenas)")
    p.add_argument("--duration", type=v.sim_duration, default=None,
                   help="simulated time, s, of --arena (default 100), of the generated arenas (default "
                        f"{ARENA_GENERATOR.duration:g}) and of the cases (default: the case's)")
    p.add_argument("--seeds", type=v.positive_int, default=20, help="seeds per setting, >= 1 (default 20)")
    p.add_argument("--first-seed", type=v.nonnegative_int, default=0,
                   help="seeds are FIRST..FIRST+SEEDS-1, FIRST >= 0 (default 0)")
    p.add_argument("--agents", type=v.int_list(2), default=None,
                   help="number of agents (>= 2), comma list (default: the scenario's; 150 for --arena)")
    p.add_argument("--n-events", type=v.int_list(2), default=None,
                   help="n_E (>= 2 and >= the n_l it is paired with), comma list (default defaults.TOPOLOGY)")
    p.add_argument("--n-landmarks", type=v.int_list(2), default=None, help="n_l (>= 2), comma list")
    p.add_argument("--nu", type=v.int_list(0, 2), default=None, help="lazy witness nu (0, 1, 2), comma list")
    p.add_argument("--window", type=v.window_list, default=None,
                   help="time window, s, comma list; 0 or 'all' = every event (of the phase)")
    p.add_argument("--find-minimum", action="store_true",
                   help="for each scenario, the smallest agents / n_events / n_landmarks (each varied alone, from "
                        "the given lists, else 50..250 / 500..3000 / 25..150) keeping P(correct) >= 0.95")
    p.add_argument("--workers", type=v.nonnegative_int, default=os.cpu_count() or 1,
                   help="local worker processes (default os.cpu_count(); 0 = serial in this process)")
    p.add_argument("--dask", default=None, metavar="ADDRESS",
                   help="submit the tasks to this running dask.distributed scheduler (e.g. tcp://host:8786) "
                        "instead of the local pool")
    p.add_argument("--no-plots", action="store_true", help="do not write PNG plots")
    p.add_argument("--out", required=True, type=Path, help="output directory")
    p.set_defaults(func=run)
    v.add_check(p, _check)


def _check(args: argparse.Namespace) -> None:
    """Every (n_events, n_landmarks) pair the study will estimate has n_events >= n_landmarks.

    As ``study.tasks.make_plan`` pairs them: a list of one value sets the base
    (else the base is ``defaults.TOPOLOGY``'s), a list of two or more is swept
    with the other at its base; ``--find-minimum`` sweeps the unset ones.
    """
    from swarm_topo_ros.defaults import TOPOLOGY
    from swarm_topo_ros.study.runner import MINIMUM_CANDIDATES

    def values(given, axis):
        if given is None and args.find_minimum:
            given = list(MINIMUM_CANDIDATES[axis])
        return given or []

    ne, nl = values(args.n_events, "n_events"), values(args.n_landmarks, "n_landmarks")
    base_ne = ne[0] if len(ne) == 1 else TOPOLOGY.n_events
    base_nl = nl[0] if len(nl) == 1 else TOPOLOGY.n_landmarks
    pairs = [(base_ne, base_nl)] + [(x, base_nl) for x in ne if len(ne) > 1] + [(base_ne, x) for x in nl if len(nl) > 1]
    for e, lm in pairs:
        v.check_events_vs_landmarks(e, lm)


def run(args: argparse.Namespace) -> int:
    from swarm_topo_ros.jsonio import json_safe
    from swarm_topo_ros.sim.arena import ArenaError
    from swarm_topo_ros.study.execute import print_progress
    from swarm_topo_ros.study.report import plot_axis, render_tables
    from swarm_topo_ros.study.runner import MINIMUM_CANDIDATES, run_study
    from swarm_topo_ros.study.scenarios import arena_scenario, generated_scenarios, named_scenario
    from swarm_topo_ros.study.tasks import make_plan

    if args.scenario == [MAP_SCENARIO]:
        return _map_study(args)
    names = args.scenario if args.scenario is not None else ([] if args.arena else None)
    if names is None:
        from swarm_topo_ros.study.scenarios import SCENARIO_NAMES
        names = list(SCENARIO_NAMES)
    try:
        scenarios = [named_scenario(n, duration=None if n == "switching" else args.duration)
                     for n in names if n != "generated"]
        if args.arena:
            scenarios.append(arena_scenario(args.arena, args.motion or "NM", args.duration or 100.0, 150))
    except (ArenaError, ValueError) as exc:
        raise SystemExit(f"swarm-topo: {exc}") from None
    if "generated" in names:
        try:
            scenarios.extend(generated_scenarios(args.first_arena, args.arenas, args.holes, motion=args.motion or "RW",
                                                 duration=args.duration, size=args.arena_size,
                                                 min_hole=args.min_hole))
        except ArenaError as exc:  # impossible generator options (e.g. 3 holes in a 400 mm arena)
            print(f"swarm-topo: {exc}", file=sys.stderr)
            return 2
    if not scenarios:
        raise SystemExit("swarm-topo: nothing to study (give --scenario or --arena)")
    axes = {"agents": args.agents, "n_events": args.n_events, "n_landmarks": args.n_landmarks,
            "nu": args.nu, "window": args.window}
    if args.find_minimum:
        for axis, cand in MINIMUM_CANDIDATES.items():
            if axes[axis] is None:
                axes[axis] = list(cand)
    plan = make_plan(scenarios, list(range(args.first_seed, args.first_seed + args.seeds)), axes)
    _one_thread_per_worker()
    where = f"dask at {args.dask}" if args.dask else (f"{args.workers} local workers" if args.workers > 0 else "serial")
    print(f"study: {len(scenarios)} scenario(s) ({', '.join(s.name for s in scenarios)}), {args.seeds} seeds, "
          f"{len(plan.tasks)} simulations, {plan.n_estimates} estimates on {where}", file=sys.stderr, flush=True)
    command = "swarm-topo study " + " ".join(shlex.quote(a) for a in _argv_after_study())
    study = run_study(plan, workers=args.workers, dask=args.dask, find_min=args.find_minimum,
                      progress=print_progress, command=command)
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    (out / "results.json").write_text(json.dumps(json_safe(study), indent=1, allow_nan=False) + "\n")
    text = render_tables(study)
    (out / "tables.md").write_text(text)
    if not args.no_plots:
        for axis in study["config"]["sweeps"]:
            plot_axis(study["tables"], axis, out / f"p_correct_{axis}.png")
    print(text)
    print(f"wrote {out / 'results.json'}, {out / 'tables.md'}"
          f"{'' if args.no_plots or not plan.sweeps else ' and plots'} ({study['wall_time_s']:.1f} s)",
          file=sys.stderr)
    return 0


def _one_thread_per_worker() -> None:
    """One BLAS/OpenMP thread per worker process: the workers are the parallelism."""
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")


def _map_study(args: argparse.Namespace) -> int:
    """``--scenario generated-map``: runs, tables.md, results.json (study/map_study.py)."""
    from swarm_topo_ros.jsonio import json_safe
    from swarm_topo_ros.study.execute import run_dask, run_local
    from swarm_topo_ros.study.map_study import (
        MAX_DURATION,
        MIN_HOLE,
        map_markdown,
        map_table,
        map_trials,
        run_map_trial,
    )

    seeds = list(range(args.first_seed, args.first_seed + args.seeds))
    trials = map_trials(args.first_arena, args.arenas, seeds, args.min_hole or MIN_HOLE, args.duration or MAX_DURATION)
    _one_thread_per_worker()

    def progress(i: int, n: int, r: dict) -> None:
        print(f"[{i}/{n}] {r.get('arena', r.get('error'))} seed {r['seed']}: "
              f"{r.get('map', {}).get('text', '')} ({'correct' if r.get('correct') else 'wrong'}, "
              f"{r.get('wall_time', 0.0):.0f} s)", file=sys.stderr, flush=True)

    print(f"study: {len(trials)} adaptive runs ({args.arenas} arenas x {args.seeds} seeds)", file=sys.stderr)
    records = (run_dask(trials, args.dask, progress, run_map_trial) if args.dask
               else run_local(trials, args.workers, progress, run_map_trial))
    failed = [r for r in records if "error" in r]
    for r in failed:
        print(f"swarm-topo: arena {r['arena_seed']}: {r['error']}", file=sys.stderr)
    text = map_markdown(map_table(records), f"final maps of {len(records) - len(failed)} adaptive runs, generator "
                                            f"seeds {args.first_arena}..{args.first_arena + args.arenas - 1}, "
                                            f"seeds {seeds[0]}..{seeds[-1]}")
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    command = "swarm-topo study " + " ".join(shlex.quote(a) for a in _argv_after_study())
    (out / "results.json").write_text(json.dumps(json_safe({"command": command, "runs": records}), indent=1,
                                                 allow_nan=False) + "\n")
    (out / "tables.md").write_text(text)
    print(text)
    print(f"wrote {out / 'results.json'}, {out / 'tables.md'}", file=sys.stderr)
    return 1 if failed and len(failed) == len(records) else 0


def main(argv: list[str] | None = None) -> int:
    """``python -m swarm_topo_ros.cli.study ...``: this subcommand alone (same options as ``swarm-topo study``)."""
    parser = argparse.ArgumentParser(prog="swarm-topo")
    add_parser(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(["study", *(sys.argv[1:] if argv is None else argv)])
    v.run_checks(args)
    return int(args.func(args) or 0)


if __name__ == "__main__":
    sys.exit(main())
