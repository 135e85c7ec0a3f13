"""The controller node: a switching schedule of motion models, applied to every biobot's ``tau_exit``.

``ControllerNode`` ("controller", ``use_sim_time`` true unless overridden)
runs a schedule of phases (default ``defaults.TABLE_II_PHASES``: NM [0, 40]
-> WF [40, 150] -> RW [150, 300] -> WF [300, 400] s).  The schedule logic
(parsing, validation) is pure code in :mod:`swarm_topo_ros.control.schedule`, and which phase runs
at a sim time is :class:`~swarm_topo_ros.protocol.schedule_follower.ScheduleFollower`'s (the closed
loop asks it too); this node only talks ROS:

1. start-up: it waits (up to ``startup_timeout`` wall s) for the
   ``set_parameters`` service of every biobot (names from ``biobots``, or ``biobot_000`` ..
   from ``agents``), naming the ones that did not appear;
2. phase 0 at once, then phase k+1 when ``/clock`` reaches phase k's
   ``t_end`` (the emulator, with ``controller_hold``, waits there): it sets
   ``tau_exit`` on EVERY biobot through its ``set_parameters`` service (one
   plain ``SetParameters`` client per biobot), all requests in
   flight at once; a request not answered within ``request_timeout`` wall s
   is sent again (setting a value is idempotent: with Fast DDS the first
   response of a just-discovered client can be lost) until ``switch_timeout``
   wall s have passed;
3. then it publishes ``ControllerPhase`` on ``/controller/phase`` (reliable,
   transient local, depth 1) with ``n_switched`` / ``n_failed``, and logs an
   error naming each biobot that refused (with its reason) or did not answer;
4. at the last phase's ``t_end`` it publishes the same phase with
   ``finished = true`` (the emulator's release and the base station's cue
   for the last phase-end barcode).

Timeouts are on the steady (wall) clock: sim time stands still while the
emulator waits for this node.  Nothing here blocks the executor; futures are
completed by the executor and inspected in callbacks.

The node holds a :class:`~swarm_topo_ros.nodes.biobot_switcher.BiobotSwitcher`
(start-up wait, parameter-service requests, re-sends, timeouts, failed
biobots named) and the phase output and guarded sim clock of
:mod:`~swarm_topo_ros.nodes.controller_common`;
``adaptive_controller.AdaptiveControllerNode`` is the other controller.

Parameters (read-only after start; plus the shared ones of ``controller_common``: biobots, agents,
startup_timeout, min_phase_subscribers, switch_timeout, request_timeout, exit_when_finished, clock_hold,
timing_file):
    mode (str): "schedule" (this node; for introspection).
    schedule_file (str): YAML/JSON list of {name, motion, t_start, t_end}; "" = not used.
    phase_names, phase_motions (string arrays), phase_starts, phase_ends (double arrays, s):
        the schedule as parameters (used when schedule_file is ""; all empty = Table II).
    switch_tolerance (double, s): phase k ends when /clock >= t_end - this (default ``timebase.MATCH_TOL``, 1e-6).
"""
from __future__ import annotations

from collections.abc import Sequence

from rclpy.context import Context
from rclpy.parameter import Parameter

from swarm_topo_ros.control import schedule as sched
from swarm_topo_ros.defaults import TABLE_II_PHASES, Phase
from swarm_topo_ros.nodes.controller_common import ControllerNodeBase, controller_main, wire_controller
from swarm_topo_ros.nodes.params import freeze_use_sim_time, read_only
from swarm_topo_ros.protocol.schedule_follower import FINISH, SWITCH, ScheduleFollower
from swarm_topo_ros.protocol.switch_round import SwitchResult
from swarm_topo_ros.timebase import MATCH_TOL

__all__ = ["ControllerNode", "main"]


class ControllerNode(ControllerNodeBase):
    """Runs the schedule on the biobots (see the module docstring).

    Args:
        context: rclpy context (default: the global one).
        parameter_overrides: list of ``rclpy.parameter.Parameter``.
        phases: a schedule (sequence of ``Phase``) overriding the parameters (validated).

    Attributes (besides ``controller_common.ControllerNodeBase``'s: cfg, t_sim, finished, error):
        phases: the validated schedule; follower: which phase runs at a sim time.
        switcher: the :class:`~swarm_topo_ros.nodes.biobot_switcher.BiobotSwitcher` (its ``results``: one
            per phase started, ``current``: the latest phase's index).
        output: the phase output (its ``published``: every ControllerPhase message).
        sim_clock: the guarded sim clock.
    """

    def __init__(self, *, context: Context | None = None, parameter_overrides: list[Parameter] | None = None,
                 phases: Sequence[Phase] | None = None) -> None:
        super().__init__("schedule", context=context, parameter_overrides=parameter_overrides)
        p = self.declare_parameter
        schedule_file = str(p("schedule_file", "", read_only("YAML/JSON schedule file ('' = parameters)")).value)
        names = p("phase_names", Parameter.Type.STRING_ARRAY, read_only("phase names")).value
        motions = p("phase_motions", Parameter.Type.STRING_ARRAY, read_only("phase motions NM/WF/RW")).value
        starts = p("phase_starts", Parameter.Type.DOUBLE_ARRAY, read_only("phase starts, s")).value
        ends = p("phase_ends", Parameter.Type.DOUBLE_ARRAY, read_only("phase ends, s")).value
        self.switch_tolerance = float(p("switch_tolerance", MATCH_TOL, read_only("phase ends at /clock >= t_end - this, s")).value)
        if not self.switch_tolerance >= 0:
            raise ValueError(f"bad controller parameters: switch_tolerance={self.switch_tolerance} (>= 0)")
        if phases is not None:
            self.phases = sched.validate(phases, "given to ControllerNode")
        elif schedule_file:
            self.phases = sched.load_schedule(schedule_file)
        elif any([names, motions, starts, ends]):
            self.phases = sched.from_arrays(names or [], motions or [], starts or [], ends or [])
        else:
            self.phases = TABLE_II_PHASES
        self.follower = ScheduleFollower(self.phases, self.switch_tolerance)
        w = wire_controller(self, self.cfg, self.t_init, on_ready=lambda: self._switch(0), on_switched=self._switched,
                            on_clock=self._advance, on_tick=lambda now: None,
                            first_start=lambda: float(self.phases[0].t_start) if self.phases else None)
        self.switcher, self.output, self.sim_clock = w.switcher, w.output, w.sim_clock
        freeze_use_sim_time(self)
        self.get_logger().info(
            f"{len(self.phases)} phases ("
            + ", ".join(f"{ph.name} {ph.motion} [{ph.t_start:g}, {ph.t_end:g}] s" for ph in self.phases)
            + f") on {len(self.cfg.biobots)} biobots; waiting up to {self.cfg.startup_timeout:g} s for their "
            "services")

    def _switch(self, index: int) -> None:
        self.switcher.switch(index, self.phases[index], self.t_sim)

    def _switched(self, sw: SwitchResult) -> None:
        self.output.publish(sw, self.t_sim)
        # The clock may already be at (or past) this phase's end (no hold, or a zero-wait run).
        self._advance()

    def _advance(self) -> None:
        """Start the phase the sim time has reached, or finish (only between switches)."""
        if self.switcher.current is None or self.switcher.switching or self.finished:
            return
        step = self.follower.step(self.t_sim, self.switcher.current)
        if step.kind == FINISH:
            self.finished = True
            self.output.publish(self.switcher.results[-1], self.t_sim, finished=True)
            self.get_logger().info(f"schedule finished at sim t = {self.t_sim:g} s")
        elif step.kind == SWITCH and step.index is not None:
            if step.skipped:
                self.get_logger().warning(f"sim time jumped to {self.t_sim:g} s: phases {', '.join(step.skipped)} "
                                          "skipped (run the emulator with controller_hold)")
            self._switch(step.index)


def main(args=None) -> int:
    """``controller`` console script: run the schedule; spin until SIGINT/SIGTERM (or finished)."""
    return controller_main(ControllerNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
