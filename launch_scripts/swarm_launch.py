#!/usr/bin/env python3
"""Launch the swarm_topo_ros node graph (emulator + biobots, base station, controller) as separate processes.

A thin script: the logic is in ``swarm_topo_ros.launch.runner`` and the
options are those of ``swarm-topo run`` (see ``--help``).  Example:

    python launch_scripts/swarm_launch.py --scenario switching --out out/demo
"""
import sys

from swarm_topo_ros.cli import main

if __name__ == "__main__":
    sys.exit(main(["run", *sys.argv[1:]]))
