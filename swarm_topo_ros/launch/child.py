"""Entry of a launched node process: ``python -m swarm_topo_ros.launch.child MODULE [--ros-args ...]``.

Imports ``MODULE`` (e.g. ``swarm_topo_ros.nodes.emulator``) and returns its
``main()``, with ``sys.argv = [MODULE, *rest]`` so ``rclpy.init()`` sees the
ROS arguments.  On Linux it first asks the kernel to send SIGTERM to this
process when the launcher dies (``PR_SET_PDEATHSIG``), so a killed launcher
leaves no orphan holding a DDS domain.
"""
from __future__ import annotations

import importlib
import sys

from swarm_topo_ros.parent_death import die_with_parent


def main() -> int:
    if len(sys.argv) < 2:
        print("usage: python -m swarm_topo_ros.launch.child MODULE [--ros-args ...]", file=sys.stderr)
        return 2
    module = sys.argv[1]
    die_with_parent()
    sys.argv = [module, *sys.argv[2:]]
    entry = importlib.import_module(module).main
    return int(entry() or 0)


if __name__ == "__main__":
    raise SystemExit(main())
