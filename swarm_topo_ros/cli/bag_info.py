"""``swarm-topo bag-info BAG``: topics, types, counts, duration of a bag (a stand-in for ``ros2 bag info``)."""
from __future__ import annotations

import argparse
import json
from pathlib import Path


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("bag-info", help="print the topics, types, counts and duration of a rosbag2 bag",
                       description="Print what a rosbag2 bag (directory with metadata.yaml and an .mcap file) "
                                   "holds, in the layout of 'ros2 bag info', plus its encounter tags and last "
                                   "swarm status. A bag left by a killed recorder is read as far as it is intact "
                                   "and reported incomplete (exit 1); 'swarm-topo bag-repair BAG' fixes it. A bag "
                                   "that lacks tags its own last /swarm/status counts is reported incomplete too, "
                                   "with how many (exit 1). A "
                                   "path that is not a readable bag (no such directory, a storage file missing) "
                                   "is one line, exit 2.")
    p.add_argument("bag", type=Path, metavar="BAG", help="bag directory (or its .mcap file)")
    p.add_argument("--json", action="store_true", help="print JSON instead of text")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from swarm_topo_ros.bag import BagError, bag_info, format_info
    from swarm_topo_ros.cli.common import bad_input
    from swarm_topo_ros.jsonio import json_safe

    try:
        info = bag_info(args.bag)
    except BagError as exc:  # not a bag, or a storage file missing: exit 2
        bad_input(str(exc))
    print(json.dumps(json_safe(info), indent=2) if args.json else format_info(info))
    return 0 if info["complete"] else 1
