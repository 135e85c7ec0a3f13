"""``swarm-topo arena generate``: a seeded random arena written as a GeoJSON file (mm)."""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from swarm_topo_ros.cli import validate as v
from swarm_topo_ros.defaults import ARENA_GENERATOR, ARENA_SIZES, EXPLORED


def _seed(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        v = -1
    if v < 0:
        raise argparse.ArgumentTypeError(f"must be an integer >= 0, got {text}")
    return v


def _int_in(lo: int, hi: int):
    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            v = lo - 1
        if not lo <= v <= hi:
            raise argparse.ArgumentTypeError(f"must be an integer in {lo}..{hi}, got {text}")
        return v

    return parse


def _size(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        v = math.nan
    if not (math.isfinite(v) and v > 0):
        raise argparse.ArgumentTypeError(f"must be a finite number of mm > 0, got {text}")
    return v


def add_parser(sub: argparse._SubParsersAction) -> None:
    g = ARENA_GENERATOR
    p = sub.add_parser("arena", help="random arenas: write seeded generated arenas as GeoJSON files (mm)",
                       description="Arena tools. 'swarm-topo arena generate --help' for the generator.")
    actions = p.add_subparsers(dest="arena_action", required=True, metavar="ACTION",
                               help="generate: a seeded random arena as a GeoJSON file")
    gen = actions.add_parser(
        "generate", help="a seeded random arena as a GeoJSON file (mm)",
        description="Draw a random arena, fully determined by the options, and write it as a GeoJSON Feature "
                    "(coordinates in mm; usable as '--arena FILE' of the other commands). Rooms are convex or "
                    f"concave (rectangles, polygons, L/T/U shapes, blobs, stars); holes are at least "
                    f"{g.hole_min_size:g} mm across and {g.hole_clearance:g} mm from every wall and other hole; "
                    f"regions are joined by straight passages {g.passage_width_min:g}-{g.passage_width_max:g} mm "
                    f"wide and {g.passage_length_min:g}-{g.passage_length_max:g} mm long (narrower than "
                    f"{ARENA_SIZES.narrow_passage:g} mm, so the ground-truth map splits the regions there). "
                    "Prints one line: name, size, holes, regions and the ground truth. Numbers: "
                    "swarm_topo_ros.defaults.ArenaGeneratorParams.")
    gen.add_argument("--seed", type=_seed, required=True,
                     help="generator seed, integer >= 0: same options, same arena (seeds below "
                          f"{g.heldout_first_seed} are for tuning, {g.heldout_first_seed} and up held out for reporting)")
    gen.add_argument("--holes", type=_int_in(0, g.max_holes), default=None,
                     help=f"number of holes, 0..{g.max_holes} (default: random among the counts that fit)")
    gen.add_argument("--regions", type=_int_in(1, g.max_regions), default=None,
                     help=f"rooms joined by narrow passages, 1..{g.max_regions} (default {g.default_regions})")
    gen.add_argument("--size", type=_size, default=None, metavar="MM",
                     help=f"largest extent of the arena (bounding-box side), mm, {g.size_min:g}..{g.size_max:g} "
                          "(default: random in that range, large enough for the holes)")
    gen.add_argument("--min-hole", type=v.min_hole, default=None, metavar="MM",
                     help=f"smallest hole width (diameter of its largest inscribed disc), mm, >= "
                          f"{g.hole_min_size:g} (default {g.hole_min_size:g}); e.g. "
                          f"{EXPLORED.unambiguous_factor * EXPLORED.resolved_hole_diameter:g} = "
                          f"{EXPLORED.unambiguous_factor:g} x the map's resolution "
                          f"({EXPLORED.resolved_hole_diameter:g} mm): every hole must then be found, "
                          "the unambiguous arenas of docs/accuracy.md")
    gen.add_argument("--out", type=Path, required=True, metavar="FILE.geojson",
                     help="output GeoJSON file (parent directories are created)")
    gen.set_defaults(func=run_generate)


def run_generate(args: argparse.Namespace) -> int:
    import dataclasses

    from swarm_topo_ros.sim.arena import ArenaError
    from swarm_topo_ros.sim.arena_generator import generate_arena, save_arena_geojson

    params = ARENA_GENERATOR if args.min_hole is None else dataclasses.replace(ARENA_GENERATOR,
                                                                               hole_min_size=args.min_hole)
    try:
        arena = generate_arena(args.seed, holes=args.holes, regions=args.regions, size=args.size, params=params)
    except ArenaError as exc:
        print(f"swarm-topo: {exc}", file=sys.stderr)
        return 2
    try:
        out = save_arena_geojson(arena, args.out)
    except OSError as exc:
        raise SystemExit(f"swarm-topo: cannot write {args.out}: {exc}") from None
    x0, y0, x1, y1 = arena.bounds
    b0, b1 = arena.truth_interior()
    regions = arena.truth_map()["regions"]
    print(f"{arena.name}: {x1 - x0:.0f} x {y1 - y0:.0f} mm, {b1} hole{'s' if b1 != 1 else ''}, {len(regions)} "
          f"region{'s' if len(regions) != 1 else ''} (holes {', '.join(str(r['holes']) for r in regions)}), "
          f"truth interior ({b0}, {b1}), boundary {arena.truth_boundary()} -> {out}")
    return 0
