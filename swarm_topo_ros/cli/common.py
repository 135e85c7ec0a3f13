"""Argument helpers shared by the subcommands."""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import NoReturn

from swarm_topo_ros.cli.validate import nonnegative_int
from swarm_topo_ros.sim.arena import Arena, ArenaError, load_arena


def add_arena_arg(p: argparse.ArgumentParser, default: str = "d1") -> None:
    p.add_argument("--arena", default=default, metavar="{d1,d2,d3,FILE}",
                   help="built-in arena d1 (octagon), d2 (octagon with a hole), d3 (two octagons "
                        "joined by a passage, one with a hole) or a GeoJSON/WKT file in mm "
                        f"(default {default})")


def add_seed_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument("--seed", type=nonnegative_int, default=0,
                   help="random seed, >= 0: same seed, same run (default 0)")


def bad_input(message: str) -> NoReturn:
    """Exit with code 2 and one line ``swarm-topo: MESSAGE`` on stderr (a bad file or bag given by the user)."""
    print(f"swarm-topo: {message}", file=sys.stderr)
    raise SystemExit(2)


def arena_from_args(args) -> Arena:
    """The arena of ``--arena``; exits with the file and the cause on a bad one."""
    try:
        return load_arena(args.arena)
    except ArenaError as exc:
        raise SystemExit(f"swarm-topo: {exc}") from None


def json_safe(obj):
    """``obj`` with non-finite floats replaced by the strings 'inf', '-inf', 'nan' (valid JSON)."""
    if isinstance(obj, float) and not math.isfinite(obj):
        return "nan" if math.isnan(obj) else ("inf" if obj > 0 else "-inf")
    if isinstance(obj, dict):
        return {str(k): json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    if hasattr(obj, "tolist"):
        return json_safe(obj.tolist())
    return obj


def write_json(path: str | Path, obj) -> None:
    Path(path).write_text(json.dumps(json_safe(obj), indent=2) + "\n")
