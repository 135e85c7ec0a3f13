"""Stepping a world inside a single-threaded rclpy executor: back-to-back tasks, or paced by a wall timer.

Each step runs as a task of the executor, queued behind every event already
waiting (tags for an in-process base station, parameter requests, phase and
barcode messages), so one process never lets its DDS reader histories fill.
When a step is refused (a hold), the chain stops; a wall-clock poll timer
(``POLL_S``) or an input callback (:meth:`StepChain.kick`) restarts it.  With a
pacing period a wall timer takes the steps instead.  Wall-clock timers use the
steady clock: sim time stands still while the world is held.

A refused step's reason is logged when it changes; an exception in a step
goes to ``on_error`` (the world is then finished: ``finished`` must say so)
and is never lost inside a task; while no step is taken for
``heartbeat_s`` wall s, ``heartbeat()`` is called (the emulator re-publishes
its status, so late joiners learn the sim time).
"""
from __future__ import annotations

import time
from collections.abc import Callable

from rclpy.clock import Clock, ClockType
from rclpy.node import Node

__all__ = ["StepChain"]


class StepChain:
    """Drive ``step`` on ``node``'s executor whenever ``blocked()`` allows (see the module docstring).

    Args:
        node: the node whose timers run the chain (and whose logger says why a step waits).
        step: take one step.
        blocked: why the next step must wait (None: it may be taken).
        finished: True once no more steps will come.
        sim_time: the sim time now, s (for the log line of a refusal).
        on_error: called with an exception a step raised.
        heartbeat: called while no step was taken for ``heartbeat_s`` wall s.
        pace_s: wall s between steps (None: as fast as possible).
    """

    #: Wall-clock period of the poll that restarts a stopped chain, s.
    POLL_S = 0.005

    def __init__(self, node: Node, step: Callable[[], object], *, blocked: Callable[[], str | None],
                 finished: Callable[[], bool], sim_time: Callable[[], float], on_error: Callable[[Exception], None],
                 heartbeat: Callable[[], None], heartbeat_s: float, pace_s: float | None = None) -> None:
        self._node = node
        self._step, self._blocked, self._finished, self._sim_time = step, blocked, finished, sim_time
        self._on_error, self._heartbeat, self.heartbeat_s = on_error, heartbeat, heartbeat_s
        self.pace_s = pace_s
        self._executor = None
        self._queued = False
        self._last_reason: str | None = None
        self._last_step = time.perf_counter()

    def _try_step(self) -> bool:
        """One step if nothing blocks it; False if blocked (or failed)."""
        try:
            reason = self._blocked()
            if reason is not None:
                if reason != self._last_reason:
                    self._node.get_logger().info(f"sim t = {self._sim_time():.1f} s: {reason}")
                    self._last_reason = reason
                return False
            self._last_reason = None
            self._step()
            self._last_step = time.perf_counter()
            return True
        except Exception as exc:  # surfaced by the owner; never lost inside a task
            self._on_error(exc)
            return False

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
        if time.perf_counter() - self._last_step > self.heartbeat_s:
            self._heartbeat()
            self._last_step = time.perf_counter()
        self.kick()
