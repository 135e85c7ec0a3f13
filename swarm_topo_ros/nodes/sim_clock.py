"""A controller's sim time from ``/clock``, confirmed by ``/swarm/status``, with stamps the emulator could not have sent dropped.

:class:`SimClockInput` subscribes ``/clock`` and, with ``hold`` (the emulator
runs with ``controller_hold``, as the launcher starts it), ``/swarm/status``
too.  Each stream passes a :class:`~swarm_topo_ros.protocol.clock_guard.ClockGuard`
(monotone; under the hold, never past the current phase's ``t_end`` that the
owner's ``limit()`` returns).  The sim time handed on is the newest admitted
``/clock`` stamp, and with ``hold`` no later than the newest admitted status
stamp: the emulator publishes both every step, so a phase never ends on a
clock its status does not confirm.  A refused stamp is counted and warned
about (once per 5 s).  Times are sim time, s.
"""
from __future__ import annotations

from collections.abc import Callable

from rclpy.node import Node
from rosgraph_msgs.msg import Clock

from swarm_topo_msgs.msg import SwarmStatus
from swarm_topo_ros.defaults import ROS
from swarm_topo_ros.nodes.convert import time_to_ns
from swarm_topo_ros.nodes.qos import clock_qos, status_qos
from swarm_topo_ros.protocol.clock_guard import ClockGuard
from swarm_topo_ros.timebase import ns_to_seconds

__all__ = ["SimClockInput"]


class SimClockInput:
    """The sim time a node may act on (module docstring).

    Args:
        node: the owning rclpy node.
        hold: the emulator holds at each phase end (admit nothing past ``limit()``; confirm by status).
        limit: the current phase's ``t_end``, s (None: no phase bounds the clock).
        on_time: called with the new sim time (s) each time it advances.
    """

    def __init__(self, node: Node, hold: bool, limit: Callable[[], float | None], on_time: Callable[[float], None]) -> None:
        self._node = node
        self.hold = bool(hold)
        self._limit = limit
        self._on_time = on_time
        self.clock = ClockGuard(hold=self.hold)
        self.status = ClockGuard(hold=self.hold)
        self._last: float | None = None
        node.create_subscription(Clock, ROS.clock_topic, self._on_clock, clock_qos())
        if self.hold:
            node.create_subscription(SwarmStatus, ROS.status_topic, self._on_status, status_qos())

    @property
    def t(self) -> float:
        """The sim time to act on, s (0 before any admitted stamp)."""
        t = self.clock.t or 0.0
        return min(t, self.status.t or 0.0) if self.hold else t

    @property
    def dropped(self) -> dict[str, dict[str, int]]:
        """Refused stamps per topic and reason."""
        return {ROS.clock_topic: dict(self.clock.dropped), ROS.status_topic: dict(self.status.dropped)}

    def _admit(self, guard: ClockGuard, topic: str, t: float) -> None:
        limit = self._limit()
        if guard.admit(t, limit):
            if self._last is None or self.t > self._last:
                self._last = self.t
                self._on_time(self.t)
            return
        why = guard.last_drop[1] if guard.last_drop else ""
        self._node.get_logger().warning(
            f"{topic}: sim time {t:g} s dropped ({why}; newest accepted "
            f"{guard.t if guard.t is not None else 'none'} s, phase end {limit}): not the emulator's "
            f"clock; {guard.n_dropped} dropped so far", throttle_duration_sec=5.0)

    def _on_clock(self, msg: Clock) -> None:
        self._admit(self.clock, ROS.clock_topic, ns_to_seconds(time_to_ns(msg.clock)))

    def _on_status(self, msg: SwarmStatus) -> None:
        self._admit(self.status, ROS.status_topic, ns_to_seconds(time_to_ns(msg.stamp)))
