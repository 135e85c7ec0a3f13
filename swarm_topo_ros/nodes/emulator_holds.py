"""The emulator's holds as its node sees them: the gates, their three inputs, and why a step must wait.

:class:`EmulatorHolds` holds the :class:`~swarm_topo_ros.protocol.hold_gate.HoldGate`
(``duration``, ``controller_hold``, ``max_lead``, ``recorder_hold``) and the
:class:`~swarm_topo_ros.protocol.hold_gate.SubscriberGate` (``min_tag_subscribers``,
``min_status_subscribers``, ``match_settle``), subscribes what releases them
(``/controller/phase``; ``/barcodes``; with ``recorder_hold``, ``/recorder/status``)
and calls ``kick()`` when an input may have released a hold.  The rules are
``docs/ros_graph.md``'s; times are sim time, s, except where said wall.
"""
from __future__ import annotations

import time
from collections.abc import Callable

from rclpy.node import Node

from swarm_topo_msgs.msg import Barcode, ControllerPhase, RecorderStatus
from swarm_topo_ros.defaults import ROS
from swarm_topo_ros.nodes.convert import time_to_seconds
from swarm_topo_ros.nodes.emulator_params import EmulatorParams
from swarm_topo_ros.nodes.qos import barcode_qos, phase_qos, recorder_status_qos
from swarm_topo_ros.protocol.hold_gate import HoldGate, SubscriberGate

__all__ = ["EmulatorHolds"]


class EmulatorHolds:
    """The holds of one emulator node (see the module docstring).

    Args:
        node: the emulator node (its subscriptions).
        cfg: its parameters.
        sim_time: ``() -> `` the world's sim time now, s.
        kick: called when an input may have released a hold.

    Attributes:
        gate, subscribers: the two gates.
        first_phase_at: ``time.monotonic()`` s of the first ``/controller/phase`` (None before).
    """

    def __init__(self, node: Node, cfg: EmulatorParams, sim_time: Callable[[], float],
                 kick: Callable[[], None]) -> None:
        self.gate = HoldGate(cfg.duration, cfg.controller_hold, cfg.max_lead, t0=sim_time(),
                             recorder_hold=cfg.recorder_hold)
        self.subscribers = SubscriberGate(cfg.min_tag_subscribers, cfg.min_status_subscribers, cfg.match_settle)
        self.first_phase_at: float | None = None
        self._kick, self._sim_time = kick, sim_time
        node.create_subscription(ControllerPhase, ROS.phase_topic, self._on_phase, phase_qos())
        node.create_subscription(Barcode, ROS.barcode_topic, self._on_barcode, barcode_qos())
        if cfg.recorder_hold:
            node.create_subscription(RecorderStatus, ROS.recorder_status_topic, self._on_recorder,
                                     recorder_status_qos())

    def blocked(self, t: float, dt: float, tags_published: int, tag_readers: Callable[[], int],
                status_readers: Callable[[], int]) -> str | None:
        """Why the step from sim time ``t`` s (``dt`` s long) cannot be taken now (None if it can);
        ``tag_readers()`` / ``status_readers()``: matched readers now (the fewest over the biobots' writers)."""
        if self.gate.done:
            return "duration reached"
        if not self.subscribers.ok:
            reason = self.subscribers.check(time.monotonic(), tag_readers, status_readers)
            if reason is not None:
                return reason
        return self.gate.blocked(t, dt, tags_published)

    def _on_phase(self, msg: ControllerPhase) -> None:
        if self.first_phase_at is None:
            self.first_phase_at = time.monotonic()
        self.gate.on_phase(float(msg.t_end), bool(msg.finished), self._sim_time())
        self._kick()

    def _on_barcode(self, msg: Barcode) -> None:
        if self.gate.on_barcode(float(msg.window_end)):
            self._kick()

    def _on_recorder(self, msg: RecorderStatus) -> None:
        self.gate.on_recorder(time_to_seconds(msg.stamp), int(msg.tags_recorded))
        self._kick()
