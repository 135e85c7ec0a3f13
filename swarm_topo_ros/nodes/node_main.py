"""The one ``main()`` shape of the node console scripts: init, build, spin, shut down - in that order.

Why the order matters: rclpy's own SIGINT handler shuts the context down
inside the signal, while callbacks and the base station's worker thread are
still running; they then published into a closed context (``Failed to
publish: publisher's context is invalid``, ``[FATAL] Exception in 'timers'
callback``).  Here a SIGINT/SIGTERM only asks the spin loop to return; the
node (its timers, publishers and worker) is destroyed next, and rclpy is
shut down last.
"""
from __future__ import annotations

import os
import signal
from collections.abc import Callable
from typing import Any


class StopRequest:
    """Set by the first SIGINT/SIGTERM; call it in the spin loop (``while not stop(): ...``).

    ``state`` is "building", "spinning" or "teardown".  A signal while the
    node is built (nothing runs yet), or a second one while spinning, raises
    ``KeyboardInterrupt`` at once; one during the teardown ends the process
    (``os._exit``) - the node is being destroyed and asked twice.
    """

    SIGNALS = (signal.SIGINT, signal.SIGTERM)

    def __init__(self) -> None:
        self.signum: int | None = None
        self.state = "building"
        self._old: dict = {}

    def __call__(self) -> bool:
        return self.signum is not None

    def _on_signal(self, signum, _frame) -> None:
        if self.state == "teardown":
            os._exit(128 + signum)
        if self.signum is not None or self.state != "spinning":
            self.signum = signum
            raise KeyboardInterrupt
        self.signum = signum

    def install(self) -> None:
        self._old = {s: signal.signal(s, self._on_signal) for s in self.SIGNALS}

    def restore(self) -> None:
        for s, handler in self._old.items():
            signal.signal(s, handler)
        self._old = {}


def node_main(name: str, make: Callable[[], Any], spin: Callable[[Any, Any, StopRequest], int],
              args=None) -> int:
    """Run a node (and the nodes it owns) on an ``EventsExecutor`` until ``spin`` returns.

    ``make()`` builds the node; a ``ValueError`` from it (a bad parameter,
    arena, schedule or seed bag) or an rclpy ``ParameterException`` (a value
    of the wrong type) is logged without a traceback and gives exit code 2.
    A node with ``all_nodes()`` (the emulator and its biobots) has all of
    them added to the executor.  ``spin(node, executor, stop)`` returns the
    exit code and must return soon after ``stop()`` becomes true (the first
    SIGINT/SIGTERM: exit code 0).  The node is destroyed, then rclpy shut
    down, in every case.
    """
    import rclpy
    from rclpy.exceptions import ParameterException
    from rclpy.executors import ExternalShutdownException
    from rclpy.experimental import EventsExecutor
    from rclpy.signals import SignalHandlerOptions

    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    stop = StopRequest()
    stop.install()
    node = None
    try:
        try:
            node = make()
        except (ValueError, ParameterException) as exc:  # ParameterException: e.g. -p flag:=maybe for a bool
            rclpy.logging.get_logger(name).error(str(exc))
            return 2
        executor = EventsExecutor()
        for nd in node.all_nodes() if hasattr(node, "all_nodes") else [node]:
            executor.add_node(nd)
        stop.state = "spinning"
        return spin(node, executor, stop)
    except (KeyboardInterrupt, ExternalShutdownException):
        return 0
    finally:
        stop.state = "teardown"
        try:
            if node is not None:
                node.destroy_node()
        finally:
            rclpy.try_shutdown()
            stop.restore()
