"""Entry of a launched node process: ``python -m swarm_topo_ros.launch.child MODULE [--ros-args ...]``.

Imports ``MODULE`` (e.g. ``swarm_topo_ros.nodes.emulator``) and returns its
``main()``, with ``sys.argv = [MODULE, *rest]`` so ``rclpy.init()`` sees the
ROS arguments.  On Linux it first asks the kernel to send SIGTERM to this
process when the launcher dies (``PR_SET_PDEATHSIG``), so a killed launcher
leaves no orphan holding a DDS domain.
"""
from __future__ import annotations

import importlib
import os
import signal
import sys

PR_SET_PDEATHSIG = 1


def _die_with_parent() -> None:
    if not sys.platform.startswith("linux"):
        return
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        parent = os.getppid()
        libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGTERM), 0, 0, 0)
        if os.getppid() != parent or parent == 1:  # the launcher died before prctl
            os.kill(os.getpid(), signal.SIGTERM)
    except (OSError, AttributeError):
        pass


def main() -> int:
    if len(sys.argv) < 2:
        print("usage: python -m swarm_topo_ros.launch.child MODULE [--ros-args ...]", file=sys.stderr)
        return 2
    module = sys.argv[1]
    _die_with_parent()
    sys.argv = [module, *sys.argv[2:]]
    entry = importlib.import_module(module).main
    return int(entry() or 0)


if __name__ == "__main__":
    raise SystemExit(main())
