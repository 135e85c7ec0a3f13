"""The ``swarm-topo`` command: one module per subcommand.

Each module in :data:`SUBCOMMANDS` defines ``add_parser(subparsers)`` (which
registers its sub-parser and sets ``func`` to a callable taking the parsed
arguments and returning an exit code).
"""
from __future__ import annotations

import argparse
import importlib
import sys

#: Subcommand modules of this package, in the order ``--help`` lists them.
SUBCOMMANDS = [
    "simulate",
    "case",
    "estimate",
    "study",
    "bag_info",
    "bag_repair",
    "analyze",
    "replay",
    "run",
    "animate",
    "arena",
]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="swarm-topo",
        description="Topological mapping from encounter events of an emulated biobot swarm "
                    "(units: mm, s). Run 'swarm-topo COMMAND --help' for each command.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in SUBCOMMANDS:
        importlib.import_module(f"{__name__}.{name}").add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Parse and check every option (exit 2 on a bad one, before any work), then run the subcommand."""
    from swarm_topo_ros.cli.validate import run_checks

    args = build_parser().parse_args(argv)
    run_checks(args)
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
