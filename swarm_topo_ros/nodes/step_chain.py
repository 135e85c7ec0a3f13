"""Stepping a world inside a single-threaded rclpy executor: back-to-back tasks, or paced by a wall timer.

Each step runs as a task of the executor, queued behind every event already
waiting (tags for an in-process base station, parameter requests, phase and
barcode messages), so one process never lets its DDS reader histories fill.
When a step is refused (a hold), the chain stops; a wall-clock poll timer
(``POLL_S``) or an input callback (:meth:`StepChain.kick`) restarts it.  With a
pacing period a wall timer takes the steps instead.  Wall-clock timers use the
steady clock: sim time stands still while the world is held.
"""
from __future__ import annotations

from collections.abc import Callable

from rclpy.clock import Clock, ClockType
from rclpy.node import Node

__all__ = ["StepChain"]


class StepChain:
    """Drive ``try_step`` (returns True if it stepped) on ``node``'s executor.

    Args:
        node: the node whose timers run the chain.
        try_step: one step if allowed; True if a step was taken.
        finished: True once no more steps will come.
        on_poll: called every ``POLL_S`` wall s while not finished (e.g. a heartbeat while held).
        pace_s: wall s between steps (None: as fast as possible).
    """

    #: Wall-clock period of the poll that restarts a stopped chain, s.
    POLL_S = 0.005

    def __init__(self, node: Node, try_step: Callable[[], bool], *, finished: Callable[[], bool],
                 on_poll: Callable[[], None], pace_s: float | None = None) -> None:
        self._node = node
        self._try_step = try_step
        self._finished = finished
        self._on_poll = on_poll
        self.pace_s = pace_s
        self._executor = None
        self._queued = False

    def start(self, executor) -> None:
        """Start stepping inside ``executor`` (call once, then spin it)."""
        self._executor = executor
        wall = Clock(clock_type=ClockType.STEADY_TIME)
        self._poll_timer = self._node.create_timer(self.POLL_S, self._poll, clock=wall)
        if self.pace_s is not None:
            self._pace_timer = self._node.create_timer(self.pace_s, self._try_step, clock=wall)
        else:
            self.kick()

    def kick(self) -> None:
        """Queue the next step task unless one is queued, the run is paced, not started or finished."""
        if self._executor is not None and not self._queued and self.pace_s is None and not self._finished():
            self._queued = True
            self._executor.create_task(self._chain)

    def _chain(self) -> None:
        self._queued = False
        if self._try_step():
            self.kick()

    def _poll(self) -> None:
        if self._finished():
            return
        self._on_poll()
        self.kick()
