"""The controller node: a switching schedule of motion models, applied to every biobot's ``tau_exit``.

``ControllerNode`` ("controller", ``use_sim_time`` true unless overridden)
runs a schedule of phases (default ``defaults.TABLE_II_PHASES``: NM [0, 40]
-> WF [40, 150] -> RW [150, 300] -> WF [300, 400] s).  The schedule logic
(parsing, validation, which phase at time t) is pure code in
:mod:`swarm_topo_ros.control.schedule`; this node only talks ROS:

1. start-up: it waits (up to ``startup_timeout`` wall s) for the parameter
   services of every biobot (names from ``biobots``, or ``biobot_000`` ..
   from ``agents``), naming the ones that did not appear;
2. phase 0 at once, then phase k+1 when ``/clock`` reaches phase k's
   ``t_end`` (the emulator, with ``controller_hold``, waits there): it sets
   ``tau_exit`` on EVERY biobot through
   :class:`rclpy.parameter_client.AsyncParameterClient`, all requests in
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

Parameters (read-only after start):
    schedule_file (str): YAML/JSON list of {name, motion, t_start, t_end}; "" = not used.
    phase_names, phase_motions (string arrays), phase_starts, phase_ends (double arrays, s):
        the schedule as parameters (used when schedule_file is ""; all empty = Table II).
    biobots (string array): node names of the biobots; empty = from ``agents``.
    agents (int): number of biobots biobot_000.. (used when ``biobots`` is empty).
    startup_timeout (double, wall s): wait this long for the biobots' services (default 60).
    switch_timeout (double, wall s): give up on a biobot after this long per switch (default 10).
    request_timeout (double, wall s): re-send an unanswered request after this long (default 1).
    switch_tolerance (double, s): phase k ends when /clock >= t_end - this (default 1e-6).
    exit_when_finished (bool): :func:`main` returns once the final message is out (default false).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.clock import Clock as RclClock
from rclpy.clock import ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Header
from swarm_topo_msgs.msg import ControllerPhase

from swarm_topo_ros.control import schedule as sched
from swarm_topo_ros.defaults import ROS, TABLE_II_PHASES, Phase, biobot_name
from swarm_topo_ros.nodes.convert import seconds_to_time, time_to_ns
from swarm_topo_ros.nodes.qos import CLOCK_TOPIC, clock_qos, phase_qos

#: Wall period of the start-up poll and of the switch timeout check, s.
TICK_S = 0.02


def _ro(description: str) -> ParameterDescriptor:
    return ParameterDescriptor(description=description, read_only=True)


@dataclass
class SwitchResult:
    """Outcome of one phase start: which biobots took the new tau_exit."""

    index: int
    phase: Phase
    t_sim: float  # sim time of the switch, s
    switched: list[str] = field(default_factory=list)
    failed: dict[str, str] = field(default_factory=dict)  # name -> why
    wall_s: float = 0.0  # wall time the switch took, s

    @property
    def n_switched(self) -> int:
        return len(self.switched)

    @property
    def n_failed(self) -> int:
        return len(self.failed)


@dataclass
class _Pending:
    """One biobot's request(s) of the switch in flight."""

    futures: list
    last_sent: float


class ControllerNode(Node):
    """Runs the schedule on the biobots (see the module docstring).

    Args:
        context: rclpy context (default: the global one).
        parameter_overrides: list of ``rclpy.parameter.Parameter``.
        phases: a schedule (sequence of ``Phase``) overriding the parameters (validated).

    Attributes:
        phases: the validated schedule.
        biobots: node names of the biobots.
        results: one :class:`SwitchResult` per phase started so far.
        current: index of the current phase (None before phase 0 is published).
        finished: True once the final ``finished`` message is published.
        published: every ControllerPhase message published, in order.
    """

    def __init__(self, *, context=None, parameter_overrides=None, phases=None) -> None:
        super().__init__("controller", context=context, parameter_overrides=parameter_overrides)
        if "use_sim_time" not in self._parameter_overrides:
            self.set_parameters([Parameter("use_sim_time", Parameter.Type.BOOL, True)])
        p = self.declare_parameter
        schedule_file = str(p("schedule_file", "", _ro("YAML/JSON schedule file ('' = parameters)")).value)
        names = p("phase_names", Parameter.Type.STRING_ARRAY, _ro("phase names")).value
        motions = p("phase_motions", Parameter.Type.STRING_ARRAY, _ro("phase motions NM/WF/RW")).value
        starts = p("phase_starts", Parameter.Type.DOUBLE_ARRAY, _ro("phase starts, s")).value
        ends = p("phase_ends", Parameter.Type.DOUBLE_ARRAY, _ro("phase ends, s")).value
        biobots = p("biobots", Parameter.Type.STRING_ARRAY, _ro("biobot node names")).value
        agents = int(p("agents", 0, _ro("number of biobots biobot_000.. (if biobots is empty)")).value)
        self.startup_timeout = float(p("startup_timeout", 60.0, _ro("wall s to wait for the biobots")).value)
        self.switch_timeout = float(p("switch_timeout", 10.0, _ro("wall s per switch before a biobot fails")).value)
        self.request_timeout = float(p("request_timeout", 1.0, _ro("wall s before a request is re-sent")).value)
        self.switch_tolerance = float(p("switch_tolerance", 1e-6, _ro("phase ends at /clock >= t_end - this, s")).value)
        self.exit_when_finished = bool(p("exit_when_finished", False, _ro("main() returns when finished")).value)
        if not (self.startup_timeout >= 0 and self.switch_timeout > 0 and self.request_timeout > 0
                and self.switch_tolerance >= 0):
            raise ValueError(f"bad controller parameters: startup_timeout={self.startup_timeout} (>= 0), "
                             f"switch_timeout={self.switch_timeout} (> 0), request_timeout="
                             f"{self.request_timeout} (> 0), switch_tolerance={self.switch_tolerance} (>= 0)")

        if phases is not None:
            self.phases = sched.validate(phases, "given to ControllerNode")
        elif schedule_file:
            self.phases = sched.load_schedule(schedule_file)
        elif any([names, motions, starts, ends]):
            self.phases = sched.from_arrays(names or [], motions or [], starts or [], ends or [])
        else:
            self.phases = TABLE_II_PHASES

        if biobots:
            self.biobots = [str(b) for b in biobots]
        elif agents > 0:
            self.biobots = [biobot_name(i) for i in range(agents)]
        else:
            raise ValueError("controller: no biobots: set the parameter 'biobots' (node names) or 'agents' (count)")
        if len(set(self.biobots)) != len(self.biobots):
            raise ValueError("controller: duplicate names in 'biobots'")

        self.results: list[SwitchResult] = []
        self.published: list[ControllerPhase] = []
        self.current: int | None = None
        self.finished = False
        self.t_sim = 0.0
        self.error: Exception | None = None
        self._param_clients = {name: AsyncParameterClient(self, name) for name in self.biobots}
        self._checking = False
        self._ready: set[str] = set()
        self._startup_deadline: float | None = None
        self._switch: SwitchResult | None = None
        self._pending: dict[str, _Pending] = {}
        self._switch_t0 = 0.0
        self._pub = self.create_publisher(ControllerPhase, ROS.phase_topic, phase_qos())
        self.create_subscription(Clock, CLOCK_TOPIC, self._on_clock, clock_qos())
        self._tick_timer = self.create_timer(TICK_S, self._tick, clock=RclClock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(
            f"{len(self.phases)} phases ("
            + ", ".join(f"{ph.name} {ph.motion} [{ph.t_start:g}, {ph.t_end:g}] s" for ph in self.phases)
            + f") on {len(self.biobots)} biobots; waiting up to {self.startup_timeout:g} s for their services")

    # ------------------------------------------------------------- start-up
    def _tick(self) -> None:
        try:
            now = time.monotonic()
            if self.current is None and self._switch is None:
                self._poll_startup(now)
            elif self._switch is not None:
                self._check_switch(now)
        except Exception as exc:  # an exception would be swallowed by the executor: keep and log it
            self.error = exc
            self.get_logger().error(f"controller failed: {exc!r}")

    def _poll_startup(self, now: float) -> None:
        if self._startup_deadline is None:
            self._startup_deadline = now + self.startup_timeout
        for name, client in self._param_clients.items():
            if name not in self._ready and client.services_are_ready():
                self._ready.add(name)
        missing = [n for n in self.biobots if n not in self._ready]
        if missing and now < self._startup_deadline:
            return
        if missing:
            self.get_logger().error(
                f"{len(missing)} of {len(self.biobots)} biobots have no parameter services after "
                f"{self.startup_timeout:g} s: {', '.join(missing)}; starting anyway (they count as failed "
                "unless they answer)")
        else:
            self.get_logger().info(f"all {len(self.biobots)} biobots are up")
        self._start_phase(0)

    # ------------------------------------------------------------ switching
    def _start_phase(self, index: int) -> None:
        ph = self.phases[index]
        self._switch = SwitchResult(index, ph, self.t_sim)
        self._switch_t0 = time.monotonic()
        self._pending = {}
        self._checking = True  # no done callback may judge the switch before every request is out
        try:
            for name in self.biobots:
                fut = self._send(name, ph.tau_exit)
                self._pending[name] = _Pending([fut], self._switch_t0)
        finally:
            self._checking = False
        self._check_switch(self._switch_t0)

    def _send(self, name: str, tau_exit: float):
        fut = self._param_clients[name].set_parameters([Parameter("tau_exit", Parameter.Type.DOUBLE, float(tau_exit))])
        fut.add_done_callback(lambda _f: self._on_done())
        return fut

    def _on_done(self) -> None:
        # A future's done callback can run inside _check_switch itself (cancelling
        # or re-sending a request may invoke it at once): never re-enter.
        if self._checking:
            return
        try:
            if self._switch is not None:
                self._check_switch(time.monotonic())
        except Exception as exc:
            self.error = exc
            self.get_logger().error(f"controller failed: {exc!r}")

    def _check_switch(self, now: float) -> None:
        if self._checking:
            return
        self._checking = True
        try:
            self._check_pending(now)
        finally:
            self._checking = False
        if self._switch is not None and not self._pending:
            self._finish_switch(now)

    def _check_pending(self, now: float) -> None:
        sw = self._switch
        if sw is None:
            return
        for name in list(self._pending):
            pend = self._pending.get(name)
            if pend is None:
                continue
            done = [f for f in pend.futures if f.done()]
            if done:
                why = self._refusal(done[0])
                if why is None:
                    sw.switched.append(name)
                else:
                    sw.failed[name] = why
                for f in pend.futures:
                    if not f.done():
                        f.cancel()
                del self._pending[name]
            elif now - self._switch_t0 >= self.switch_timeout:
                sw.failed[name] = f"no answer within {self.switch_timeout:g} s ({len(pend.futures)} requests)"
                for f in pend.futures:
                    f.cancel()
                del self._pending[name]
            elif now - pend.last_sent >= self.request_timeout:
                pend.futures.append(self._send(name, sw.phase.tau_exit))
                pend.last_sent = now

    @staticmethod
    def _refusal(fut) -> str | None:
        """None if the biobot accepted the value, else why not."""
        if fut.cancelled():
            return "request cancelled"
        exc = fut.exception()
        if exc is not None:
            return f"request failed: {exc!r}"
        res = fut.result()
        results = list(getattr(res, "results", []) or [])
        if len(results) != 1:
            return f"malformed answer ({len(results)} results for 1 parameter)"
        if not results[0].successful:
            return f"refused: {results[0].reason or 'no reason given'}"
        return None

    def _finish_switch(self, now: float) -> None:
        sw = self._switch
        self._switch = None
        sw.wall_s = now - self._switch_t0
        sw.switched.sort()
        self.results.append(sw)
        self.current = sw.index
        ph = sw.phase
        if sw.failed:
            self.get_logger().error(
                f"phase {ph.name} ({ph.motion}, tau_exit {ph.tau_exit:g} s): {sw.n_failed} of {len(self.biobots)} "
                "biobots did not switch: " + "; ".join(f"{n}: {why}" for n, why in sorted(sw.failed.items())))
        self.get_logger().info(
            f"phase {ph.name} ({ph.motion}, tau_exit {ph.tau_exit:g} s, [{ph.t_start:g}, {ph.t_end:g}] s) started at "
            f"sim t = {sw.t_sim:g} s: {sw.n_switched} switched, {sw.n_failed} failed, in {sw.wall_s:.3f} s")
        self._publish(sw, finished=False)
        # The clock may already be at (or past) this phase's end (no hold, or a zero-wait run).
        self._advance()

    def _publish(self, sw: SwitchResult, finished: bool) -> None:
        ph = sw.phase
        msg = ControllerPhase(
            header=Header(stamp=seconds_to_time(self.t_sim)),
            index=sw.index, name=ph.name, motion=ph.motion, tau_exit=float(ph.tau_exit),
            t_start=float(ph.t_start), t_end=float(ph.t_end),
            n_switched=sw.n_switched, n_failed=sw.n_failed, finished=finished)
        self._pub.publish(msg)
        self.published.append(msg)

    # ---------------------------------------------------------------- clock
    def _on_clock(self, msg: Clock) -> None:
        try:
            self.t_sim = time_to_ns(msg.clock) * 1e-9
            self._advance()
        except Exception as exc:
            self.error = exc
            self.get_logger().error(f"controller failed: {exc!r}")

    def _advance(self) -> None:
        """Start the phase the sim time has reached, or finish (only between switches)."""
        if self.current is None or self._switch is not None or self.finished:
            return
        if self.t_sim < self.phases[self.current].t_end - self.switch_tolerance:
            return
        if sched.finished_at(self.phases, self.t_sim, self.switch_tolerance):
            self.finished = True
            self._publish(self.results[-1], finished=True)
            self.get_logger().info(f"schedule finished at sim t = {self.t_sim:g} s")
            return
        nxt = sched.phase_index_at(self.phases, self.t_sim, self.switch_tolerance)
        if nxt is None:  # before the schedule start: cannot happen after phase 0
            return
        if nxt > self.current + 1:
            skipped = ", ".join(ph.name for ph in self.phases[self.current + 1:nxt])
            self.get_logger().warning(f"sim time jumped to {self.t_sim:g} s: phases {skipped} skipped "
                                      "(run the emulator with controller_hold)")
        self._start_phase(nxt)


def main(args=None) -> int:
    """``controller`` console script: run the schedule; spin until SIGINT/SIGTERM (or finished)."""
    import rclpy

    from swarm_topo_ros.nodes.node_main import node_main

    def spin(node, executor) -> int:
        # spin_once loop: EventsExecutor.spin() and spin_until_future_complete without a
        # timeout are unreliable here (docs: /work/shared/ros-on-pip.md).
        while rclpy.ok(context=node.context) and node.error is None:
            executor.spin_once(timeout_sec=0.2)
            if node.exit_when_finished and node.finished:
                break
        return 1 if node.error is not None else 0

    return node_main("controller", ControllerNode, spin, args)


if __name__ == "__main__":
    raise SystemExit(main())
