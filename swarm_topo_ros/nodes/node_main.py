"""The one ``main()`` shape of the node console scripts: init, build, spin, shut down."""
from __future__ import annotations

from typing import Callable


def node_main(name: str, make: Callable[[], object], spin: Callable[[object, object], int],
              args=None) -> int:
    """Run a node (and the nodes it owns) on an ``EventsExecutor`` until ``spin`` returns.

    ``make()`` builds the node; a ``ValueError`` from it (a bad parameter,
    arena or schedule) is logged without a traceback and gives exit code 2.
    A node with ``all_nodes()`` (the emulator and its biobots) has all of them
    added to the executor.  ``spin(node, executor)`` returns the exit code;
    SIGINT/SIGTERM end it with 0.  The node is destroyed and rclpy shut down
    in every case.
    """
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.experimental import EventsExecutor

    rclpy.init(args=args)
    node = None
    try:
        try:
            node = make()
        except ValueError as exc:
            rclpy.logging.get_logger(name).error(str(exc))
            return 2
        executor = EventsExecutor()
        for nd in node.all_nodes() if hasattr(node, "all_nodes") else [node]:
            executor.add_node(nd)
        return spin(node, executor)
    except (KeyboardInterrupt, ExternalShutdownException):
        return 0
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
