"""``swarm-topo bag-repair BAG``: make the bag of a killed recorder complete again (MCAP summary, metadata.yaml)."""
from __future__ import annotations

import argparse
from pathlib import Path


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("bag-repair", help="repair a bag left by a killed recorder (rebuild metadata.yaml / MCAP)",
                       description="A recorder killed with SIGKILL leaves an MCAP file without its summary and "
                                   "footer and no metadata.yaml. This rewrites every intact message into a "
                                   "closed MCAP of the same name (the cut-off file is kept as NAME.mcap.cut) and "
                                   "writes metadata.yaml; a closed MCAP with a missing or stale metadata.yaml "
                                   "only gets its metadata.yaml rebuilt. A complete bag is left alone.")
    p.add_argument("bag", type=Path, metavar="BAG", help="bag directory")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from swarm_topo_ros.bag import BagError, repair_bag
    from swarm_topo_ros.cli.common import bad_input

    try:
        rep = repair_bag(args.bag)
    except BagError as exc:  # not a bag, or nothing to repair from (no MCAP): exit 2
        bad_input(str(exc))
    what = {"none": "already complete, nothing done",
            "metadata": "metadata.yaml rebuilt from the MCAP file",
            "rewrite": "MCAP rewritten from its intact records (cut-off file kept as *.mcap.cut), metadata.yaml "
                       "written"}[rep["action"]]
    print(f"{rep['path']}: {rep['action']}: {what}; {rep['message_count']} messages")
    for topic, n in sorted(rep.get("topics", {}).items()):
        print(f"    {topic}: {n}")
    for p in rep["problems"]:
        print(f"  was: {p}")
    return 0
