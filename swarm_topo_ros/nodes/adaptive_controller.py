"""The adaptive controller node: phases end when the base station's barcodes say so.

``AdaptiveControllerNode`` ("controller", like the schedule controller, so
the graph is the same) runs
:class:`~swarm_topo_ros.control.adaptive.AdaptivePolicy` on what the base
station publishes on ``/barcodes`` (Betti numbers, event counts, window
times) and nothing else: no positions, no arena truth.  The switching of the
biobots is its :class:`~swarm_topo_ros.nodes.biobot_switcher.BiobotSwitcher`'s.

The hold/extend protocol (the emulator runs with ``controller_hold``):

1. after start-up it switches every biobot to the first motion's tau_exit and
   publishes phase 0 (name "1") with ``t_start = 0`` and a *provisional*
   ``t_end`` = the next decision time ``T = barcode_period``: the emulator
   holds there;
2. when the base station's periodic barcode for ``T`` arrives (``phase_end``
   false, ``window_end == T``, ``phase`` = the current phase's name) the
   policy observes it (``Observation(T, betti, n_events_window,
   window_end - window_start)``):

   - the phase goes on: the same index is republished with ``t_end = T +
     barcode_period`` (the emulator steps on; the base station just updates
     the phase's end);
   - the phase ends: ``policy.end_phase(T, betti)``; if the run is not over,
     every biobot is switched to the next motion and phase k+1 (name
     ``str(k + 2)``, ``t_start = T``) is published with ``t_end = T +
     barcode_period``; if it is over, the last phase is republished with
     ``t_end = T`` and ``finished = true``.  Either way the base station's
     phase-end barcode for phase k has the window of the barcode decided on.

3. a decision whose barcode does not arrive within ``decision_timeout`` wall s
   (base station down, a different ``barcode_period``) sets ``error``: the
   node logs it and :func:`main` exits 1; a barcode for ``T`` attributed to
   another phase is an error too.

Parameters (read-only; plus the shared ones of ``controller_common``: biobots, agents,
startup_timeout, min_phase_subscribers, switch_timeout, request_timeout, exit_when_finished, clock_hold,
timing_file):
    mode (str): "adaptive" (for introspection).
    adaptive.<field> (one per field of ``AdaptiveParams``, default from it; the
        tuple ``sequence`` is a string array), e.g. ``adaptive.min_phase`` (s).
    barcode_period (double, s of sim time): the base station's (default ``ROS.barcode_period``).
    decision_timeout (double, wall s): longest wait for a decision's barcode (default 120).
    time_tolerance (double, s): a barcode is for T if |window_end - T| <= this (default ``timebase.MATCH_TOL``, 1e-6).
"""
from __future__ import annotations

import math
import time

from rclpy.context import Context
from rclpy.parameter import Parameter

from swarm_topo_msgs.msg import Barcode
from swarm_topo_ros.control.phase_record import PhaseRecord, betti_pair
from swarm_topo_ros.defaults import MOTION_TAU_EXIT, ROS
from swarm_topo_ros.nodes.adaptive_params import PREFIX, declare_adaptive_params
from swarm_topo_ros.nodes.controller_common import ControllerNodeBase, controller_main, wire_controller
from swarm_topo_ros.nodes.convert import barcode_pieces
from swarm_topo_ros.nodes.params import freeze_use_sim_time, read_only
from swarm_topo_ros.nodes.qos import barcode_qos
from swarm_topo_ros.protocol.adaptive_loop import EXTEND, FINISH, AdaptiveLoop
from swarm_topo_ros.protocol.switch_round import SwitchResult
from swarm_topo_ros.timebase import MATCH_TOL
from swarm_topo_ros.topology.significance import CONFIDENT


class AdaptiveControllerNode(ControllerNodeBase):
    """Adaptive switching from the base station's barcodes (see the module docstring).

    Attributes (besides ``controller_common.ControllerNodeBase``'s: cfg, t_sim, finished, error):
        params: the ``AdaptiveParams``.
        policy: the :class:`AdaptivePolicy` (its ``history`` holds the phases' final Betti numbers).
        records: the phases as they ran (:class:`~swarm_topo_ros.control.phase_record.PhaseRecord`).
        loop: the :class:`~swarm_topo_ros.protocol.adaptive_loop.AdaptiveLoop` that decides.
        awaiting: sim time (s) of the decision waited for (None when none is).
        switcher, output, sim_clock: as the schedule controller's (``controller.ControllerNode``).
    """

    def __init__(self, *, context: Context | None = None, parameter_overrides: list[Parameter] | None = None) -> None:
        super().__init__("adaptive", context=context, parameter_overrides=parameter_overrides)
        p = self.declare_parameter
        self.params = declare_adaptive_params(self)
        self.barcode_period = float(p("barcode_period", ROS.barcode_period,
                                      read_only("the base station's barcode period, s of sim time")).value)
        self.decision_timeout = float(p("decision_timeout", 120.0,
                                        read_only("wall s to wait for a decision's barcode")).value)
        self.time_tolerance = float(p("time_tolerance", MATCH_TOL, read_only("barcode is for T if |window_end - T| <= this, s")).value)
        if not (self.barcode_period > 0 and self.decision_timeout > 0 and self.time_tolerance >= 0):
            raise ValueError(f"bad adaptive controller parameters: barcode_period={self.barcode_period} (> 0), "
                             f"decision_timeout={self.decision_timeout} (> 0), time_tolerance={self.time_tolerance}")
        if not self.params.sequence:
            raise ValueError(f"parameter {PREFIX}sequence must not be empty")
        unknown = [m for m in self.params.sequence if m not in MOTION_TAU_EXIT]
        if unknown:
            raise ValueError(f"parameter {PREFIX}sequence: unknown motion(s) {unknown} "
                             f"(known: {', '.join(MOTION_TAU_EXIT)})")
        self.loop = AdaptiveLoop(self.params, self.barcode_period)
        self.awaiting: float | None = None
        self._deadline = math.inf
        self._barcodes: dict[float, Barcode] = {}
        w = wire_controller(self, self.cfg, self.t_init, on_ready=lambda: self._switch(0, self.loop.phase),
                            on_switched=self._switched, on_clock=lambda: None, on_tick=self._check_deadline,
                            first_start=lambda: float(self.loop.phase.t_start))
        self.switcher, self.output, self.sim_clock = w.switcher, w.output, w.sim_clock
        self.create_subscription(Barcode, ROS.barcode_topic, self._on_barcode, barcode_qos())
        freeze_use_sim_time(self)
        self.get_logger().info(f"adaptive switching ({self.params}) on {len(self.cfg.biobots)} biobots, a decision "
                               f"every {self.barcode_period:g} s; waiting up to {self.cfg.startup_timeout:g} s for "
                               "the biobots")

    # ------------------------------------------------------------- phases
    @property
    def policy(self):
        """The :class:`~swarm_topo_ros.control.adaptive.AdaptivePolicy` (its ``history``: the ended phases)."""
        return self.loop.policy

    @property
    def records(self) -> list[PhaseRecord]:
        """The ended phases as they ran."""
        return self.loop.records

    def _switch(self, index: int, phase) -> None:
        self.switcher.switch(index, phase, self.t_sim)

    def _switched(self, sw: SwitchResult) -> None:
        self.output.publish(sw, self.t_sim)
        self._await(sw.phase.t_end)

    def _await(self, t: float) -> None:
        self.awaiting = t
        self._deadline = time.monotonic() + self.decision_timeout
        self._decide()  # the barcode may be here already

    # ------------------------------------------------------------ barcodes
    def _on_barcode(self, msg: Barcode) -> None:
        try:
            if msg.phase_end or not math.isfinite(msg.window_end):
                return
            self._barcodes[round(float(msg.window_end), 6)] = msg
            self._decide()
        except Exception as exc:
            self.fail(exc)

    def _decide(self) -> None:
        T = self.awaiting
        if T is None or self.switcher.switching or self.finished or self.error is not None:
            return
        msg = next((m for t, m in self._barcodes.items() if abs(t - T) <= self.time_tolerance), None)
        if msg is None:
            return
        sw = self.switcher.results[-1]
        if msg.phase != sw.phase.name:
            raise RuntimeError(f"the barcode for sim t = {T:g} s belongs to phase {msg.phase!r}, not to the current "
                               f"phase {sw.phase.name!r}: is another controller on this domain?")
        self.awaiting = None
        self._barcodes = {t: m for t, m in self._barcodes.items() if t > T + self.time_tolerance}
        betti = betti_pair(msg.betti)
        if betti is None:
            raise RuntimeError(f"the barcode for sim t = {T:g} s has no Betti numbers")
        d = self.loop.decide(T, betti, int(msg.n_events_window), float(msg.window_end) - float(msg.window_start),
                             msg.verdict or CONFIDENT, float(msg.persistence_threshold), list(msg.previous_betti),
                             barcode_pieces(msg))
        if d.kind == EXTEND:
            sw.phase = d.phase
            self.output.publish(sw, self.t_sim)
            self._await(sw.phase.t_end)
            return
        self.get_logger().info(f"phase {sw.phase.name} ({sw.phase.motion}) ends at sim t = {T:g} s with betti "
                               f"{betti}" + ("; the run is over" if d.kind == FINISH else ""))
        if d.kind == FINISH:
            sw.phase = d.phase
            self.finished = True
            self.output.publish(sw, self.t_sim, finished=True)
            self.get_logger().info(f"adaptive run finished at sim t = {T:g} s: map: {self.policy.map().text}")
            return
        self._switch(d.index, d.phase)

    def _check_deadline(self, now: float) -> None:
        if self.awaiting is not None and not self.finished and now > self._deadline:
            raise TimeoutError(
                f"no barcode for the decision at sim t = {self.awaiting:g} s (phase "
                f"{self.switcher.results[-1].phase.name}) "
                f"within {self.decision_timeout:g} wall s: is the base station up, with barcode_period "
                f"{self.barcode_period:g} s, and the emulator running with controller_hold?")


def main(args=None) -> int:
    """``adaptive_controller`` console script: spin until SIGINT/SIGTERM, finished, or an error (exit 1)."""
    return controller_main(AdaptiveControllerNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
