"""``swarm-topo run``: the whole ROS 2 node graph as separate processes, one scenario, a summary at the end."""
from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from swarm_topo_ros.cli import validate as v
from swarm_topo_ros.defaults import MOTION, PAPER_CASES, ROS, TABLE_II_AGENTS, TABLE_II_PHASES

_CASES = "; ".join(f"case{k}: {c.arena}, {c.motion}, {c.agents} agents, {c.duration:g} s, paper betti "
                   f"{c.paper_betti}" for k, c in PAPER_CASES.items())


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "run", help="run the ROS 2 node graph (emulator, base station, controller) on a scenario",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description=(
            "Start the emulator (world + one rclpy node per biobot), the base station and the controller as "
            "separate processes on one ROS domain (localhost only), run the scenario to its end, stop "
            "everything, and write DIR/summary.json (per phase: Betti numbers of the phase-end barcode, the "
            "paper's, the arena's ground truth), DIR/barcodes.png, DIR/schedule.yaml, DIR/logs/ and "
            "DIR/ros_log/. Prints the phase table next to the paper's at the end.\n\n"
            f"Scenarios: switching: the paper's Table II on d3 with {TABLE_II_AGENTS} agents, "
            + ", ".join(f"{ph.name} {ph.motion} [{ph.t_start:g}, {ph.t_end:g}]" for ph in TABLE_II_PHASES)
            + f" s; {_CASES} (a case is one phase).\n\n"
            "Exit code 0 when every phase got its barcode, 1 if a node died, the run stalled or timed out "
            "(the node's exit code and the tail of its stderr are printed), 2 on bad options, 130 on Ctrl-C."))
    p.add_argument("--scenario", choices=["switching", "case1", "case2", "case3", "case4"], default="switching",
                   help="what to run (default switching)")
    p.add_argument("--arena", default=None, metavar="{d1,d2,d3,FILE}",
                   help="arena instead of the scenario's: d1, d2, d3 or a GeoJSON/WKT file in mm "
                        "(then no paper comparison)")
    p.add_argument("--agents", type=v.agent_count, default=None, metavar="N",
                   help="number of biobots, >= 2 (default: the scenario's); at most --max-biobots")
    p.add_argument("--max-biobots", type=v.agent_count, default=ROS.max_graph_biobots, metavar="N",
                   help=f"refuse swarms larger than N before starting anything (default {ROS.max_graph_biobots}: "
                        "what the node graph carried lossless on 2 cores, with tag shards; 1000 at 1.7-2.0x real "
                        "time, docs/ros_graph.md 'Swarm size')")
    p.add_argument("--duration", type=v.sim_duration, default=None, metavar="S",
                   help="sim time, s (default: the scenario's; switching: the Table II phases are scaled "
                        "to S and rounded to the time step)")
    p.add_argument("--seed", type=v.nonnegative_int, default=0, metavar="K",
                   help="random seed of the swarm and the base station, >= 0: same seed, same run (default 0)")
    p.add_argument("--schedule", type=Path, default=None, metavar="FILE",
                   help="YAML/JSON schedule replacing the scenario's phases: a list of {name, motion (NM/WF/RW), "
                        "t_start, t_end} in s, contiguous from 0, boundaries on the dt grid")
    p.add_argument("--controller", choices=["schedule", "adaptive"], default="schedule",
                   help="schedule (default): the scenario's phases (or --schedule); adaptive: the adaptive "
                        "controller ends each phase from the base station's barcodes (NM -> WF -> RW -> WF ...; "
                        "docs/adaptive.md); switching scenario only (any arena with --arena), not with --schedule")
    p.add_argument("--adaptive", action="append", default=[], metavar="KEY=VALUE",
                   help="an AdaptiveParams field for --controller adaptive, repeatable: e.g. min_phase=20 "
                        "max_phase=60 max_phase_rw=60 max_duration=300 (s), stable_updates=3, sequence=NM,WF,RW,WF; "
                        "--duration S is max_duration=S")
    p.add_argument("--realtime-factor", type=v.nonnegative_finite_float, default=0.0, metavar="X",
                   help="pace the emulator at X sim s per wall s; 0 = as fast as possible (default 0)")
    p.add_argument("--domain-id", type=v.domain_id, default=None, metavar="D",
                   help="ROS_DOMAIN_ID of the run, 0..232; 0..101 stay clear of Linux's ephemeral ports "
                        "(default: $ROS_DOMAIN_ID, else 0)")
    p.add_argument("--barcode-period", type=v.positive_finite_float, default=ROS.barcode_period, metavar="S",
                   help=f"sim time between the base station's periodic barcodes, s (default {ROS.barcode_period:g}); "
                        f"the emulator never runs more than {ROS.max_lead_periods:g} periods ahead of the newest "
                        "barcode")
    p.add_argument("--dt", type=v.positive_finite_float, default=MOTION.dt, metavar="S",
                   help=f"emulator time step, s (default {MOTION.dt:g})")
    p.add_argument("--record", type=Path, default=None, metavar="BAGDIR",
                   help="also record every topic into a rosbag2 directory (MCAP) with the recorder node; "
                        "BAGDIR must not exist")
    p.add_argument("--tag-auth", action="store_true",
                   help="authenticate the encounter tags: a fresh key in DIR/tag.key (mode 0600, never on the "
                        "graph) for the emulator and the base station; every tag carries its MAC and the base "
                        "station refuses tags whose MAC does not check (forged pairs included; docs/ros_graph.md)")
    p.add_argument("--tag-shards", type=v.positive_int, default=None, metavar="K",
                   help="carry the encounter tags on K topics, /encounter_tags/shard_0 .. shard_{K-1} (biobot i "
                        "on shard i mod K), one reader each in the base station and the recorder: one DDS reader "
                        f"does not carry 1000 writers (default: one shard per {ROS.max_writers_per_tag_reader} "
                        "biobots, so /encounter_tags alone up to that; docs/ros_graph.md 'Swarm size')")
    p.add_argument("--ground-truth", action="store_true",
                   help="evaluation only, for viewers (RViz, Foxglove): the emulator also publishes "
                        f"{ROS.ground_truth_markers_topic} (visualization_msgs/MarkerArray in sim time, metres, "
                        f"frame '{ROS.ground_truth_frame}': walls, holes, agents coloured by motion state, "
                        f"encounters) and the latched {ROS.ground_truth_arena_topic} (the arena as GeoJSON, mm); "
                        f"with --record the bag also holds them and {ROS.ground_truth_topic}. The base station "
                        "never reads them: the barcodes are the same with or without")
    p.add_argument("--timeout", type=v.wall_timeout, default=None, metavar="S",
                   help="wall-clock limit of the whole run, s (default 120 + 2 x the sim duration)")
    p.add_argument("--quiet", action="store_true", help="no progress lines (one per wall second otherwise)")
    p.add_argument("--no-figures", action="store_true", help="do not draw DIR/barcodes.png")
    p.add_argument("--out", required=True, type=Path, metavar="DIR", help="output directory (created)")
    p.set_defaults(func=run)
    v.add_check(p, lambda args: v.check_at_least_one_step(args.duration, args.dt))


def parse_adaptive(items: list[str]) -> dict:
    """``["min_phase=20", "sequence=NM,WF"]`` -> ``{"min_phase": 20.0, "sequence": ("NM", "WF")}``; ValueError if bad."""
    from swarm_topo_ros.control.adaptive import AdaptiveParams

    defaults = AdaptiveParams()
    out: dict[str, Any] = {}
    for item in items:
        key, sep, value = item.partition("=")
        key, value = key.strip(), value.strip()
        if not sep or not key:
            raise ValueError(f"--adaptive {item!r}: expected KEY=VALUE")
        if not hasattr(defaults, key):
            raise ValueError(f"--adaptive {item!r}: unknown key {key!r} (known: "
                             f"{', '.join(sorted(vars(defaults)))})")
        d = getattr(defaults, key)
        if isinstance(d, tuple):
            out[key] = tuple(v.strip() for v in value.split(",") if v.strip())
        elif isinstance(d, bool):
            if value.lower() not in ("true", "false"):
                raise ValueError(f"--adaptive {item!r}: expected true or false")
            out[key] = value.lower() == "true"
        else:
            try:
                out[key] = float(value)
            except ValueError:
                raise ValueError(f"--adaptive {item!r}: expected a number") from None
    return out


def _span(lo_hi: list[int]) -> str:
    """``[2, 2]`` -> "2", ``[1, 2]`` -> "1-2" (holes below the resolution may be counted or not)."""
    lo, hi = lo_hi
    return f"{lo}" if lo == hi else f"{lo}-{hi}"


def run(args: argparse.Namespace) -> int:
    import sys

    from swarm_topo_ros.launch.runner import LaunchOptions, launch, phase_table

    try:
        adaptive = parse_adaptive(args.adaptive)
    except ValueError as exc:
        print(f"swarm-topo run: {exc}", file=sys.stderr)
        return 2
    if adaptive and args.controller != "adaptive":
        print("swarm-topo run: --adaptive needs --controller adaptive", file=sys.stderr)
        return 2

    opt = LaunchOptions(out=args.out, scenario=args.scenario, arena=args.arena, agents=args.agents,
                        max_biobots=args.max_biobots,
                        duration=args.duration, seed=args.seed, schedule=args.schedule,
                        controller=args.controller, adaptive=adaptive,
                        realtime_factor=args.realtime_factor, domain_id=args.domain_id,
                        barcode_period=args.barcode_period, dt=args.dt, record=args.record, tag_auth=args.tag_auth,
                        tag_shards=args.tag_shards, ground_truth=args.ground_truth,
                        run_timeout=args.timeout, progress_period=0.0 if args.quiet else 1.0,
                        figures=not args.no_figures)
    code = launch(opt)
    summary_path = Path(args.out) / "summary.json"
    if code != 2 and summary_path.exists():
        summary = json.loads(summary_path.read_text())
        if summary.get("controller") == "adaptive":
            title = f"adaptive switching, {len(summary['phases'])} phases"
        elif summary["scenario"] == "switching":
            title = "Table II (paper) vs this run"
        else:
            title = f"{summary['scenario']}"
        print(f"\n{title}: {summary['agents']} agents on {summary['arena']}, seed {summary['seed']}"
              + (f" ({'; '.join(summary['notes'])})" if summary["notes"] else ""))
        print(phase_table(summary))
        m = summary.get("map")
        if m:
            t = m["truth"]
            print(f"\nmap: {m['text']}\n     {'correct' if m['correct'] else 'not the arena'}: the arena has "
                  f"{t['components']} component(s), {_span(t['holes'])} hole(s) and {_span(t['boundaries'])} "
                  f"wall circle(s) in {t['rooms']} room(s)")
            ex = m.get("explored_truth")
            if ex is not None and ex["covered"] != t["covered"]:
                print(f"     the swarm covered {ex['rooms']} of the rooms: against them, the map is "
                      + ("correct" if m.get("correct_explored") else "wrong"))
        rf = summary.get("realtime_factor")
        if summary.get("realtime_factor_stepping"):
            print(f"stepping: {summary['realtime_factor_stepping']:.1f}x real time (start-up excluded)")
        if summary.get("startup_s") is not None:
            from swarm_topo_ros.launch.timing import format_timing

            print(format_timing(summary))
        print(f"\n{summary['sim_time_s']:g} s of sim time in {summary['wall_time_s']:.1f} s wall"
              + (f" ({rf:.1f}x real time)" if rf else "") + f"; tags published {summary['tags_published']}, "
              f"received {summary['tags_received']}; status {summary['status']} -> {summary_path}")
    return code
