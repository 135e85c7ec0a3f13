"""The switching machinery shared by both controller nodes: tau_exit of every biobot via its parameter service.

:class:`SwitchingNode` ("controller", ``use_sim_time`` true unless overridden)
knows no schedule and no policy; its subclasses decide *what* to switch *when*
(``controller.ControllerNode``: a fixed schedule; ``adaptive_controller.
AdaptiveControllerNode``: from the base station's barcodes).  It does:

1. start-up: wait (up to ``startup_timeout`` wall s) for the
   ``set_parameters`` service of every biobot (names from ``biobots``, or
   ``biobot_000`` .. from ``agents``), naming the ones that did not appear,
   and for ``min_phase_subscribers`` matched readers of
   ``/controller/phase``; then :meth:`on_ready`.  One plain service client
   (``rcl_interfaces/srv/SetParameters`` on ``<biobot>/set_parameters``) per
   biobot, the only service the controller calls (an ``AsyncParameterClient``
   made six per biobot: 1500 clients for 250 biobots, whose discovery took
   about 11 s of each run); all are waited for at once: each wall-clock tick
   (``TICK_S``) polls ``service_is_ready`` in name order up to the first
   client not ready yet (one call walks the whole graph cache);
2. :meth:`switch` (index, phase): set ``tau_exit`` on EVERY biobot through
   its ``set_parameters`` service, all requests in
   flight at once; a request not answered within ``request_timeout`` wall s is
   sent again (setting a value is idempotent: with Fast DDS the first response
   of a just-discovered client can be lost) until ``switch_timeout`` wall s
   have passed; then :meth:`on_switched` with a :class:`SwitchResult` (an
   error is logged naming each biobot that refused, with its reason, or did
   not answer);
3. :meth:`publish_phase`: a ``ControllerPhase`` on ``/controller/phase``
   (reliable, transient local, depth 1).

Timeouts are on the steady (wall) clock: sim time stands still while the
emulator waits for this node.  Nothing here blocks the executor; futures are
completed by the executor and inspected in callbacks.  An exception in a
callback is kept in ``error`` (and logged): ``main`` exits nonzero on it.

Parameters (read-only after start):
    biobots (string array): node names of the biobots; empty = from ``agents``.
    agents (int): number of biobots biobot_000.. (used when ``biobots`` is empty).
    startup_timeout (double, wall s): wait this long for the biobots' services (default 60).
    min_phase_subscribers (int): readers of /controller/phase to wait for (same timeout) before the
        first phase (default 0).  The writer keeps depth 1, so a reader matched after a phase's
        last message never learns of that phase (the launcher: emulator, base station, its run
        monitor, the recorder).
    switch_timeout (double, wall s): give up on a biobot after this long per switch (default 10).
    request_timeout (double, wall s): re-send an unanswered request after this long (default 1).
    exit_when_finished (bool): ``main`` returns once the final message is out (default false).
    clock_hold (bool): the emulator runs with ``controller_hold`` (the launcher): a ``/clock`` past the
        published phase's ``t_end``, or going back, is not the emulator's and is dropped, counted and
        warned about, and the sim time acted on is confirmed by ``/swarm/status`` (default false:
        only a clock going back is dropped; :mod:`swarm_topo_ros.nodes.sim_clock`).
    timing_file (str): write the start-up times (``time.monotonic()`` s: node created, every
        biobot's service ready, phase readers matched, phase 0 published) and the sim-time stamps
        dropped so far (``clock_dropped``) as JSON to this file when phase 0 is out and again when
        the run is finished; "" = none (default).  The launcher puts them in ``summary.json``.
"""
from __future__ import annotations

import time

from rcl_interfaces.srv import SetParameters
from rclpy.clock import Clock as RclClock
from rclpy.clock import ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_services_default
from std_msgs.msg import Header

from swarm_topo_msgs.msg import ControllerPhase
from swarm_topo_ros.defaults import ROS, Phase, biobot_name
from swarm_topo_ros.nodes.convert import seconds_to_time
from swarm_topo_ros.nodes.params import freeze_use_sim_time, read_only
from swarm_topo_ros.nodes.qos import phase_qos
from swarm_topo_ros.nodes.sim_clock import SimClockInput
from swarm_topo_ros.nodes.timing_file import write_timing_file
from swarm_topo_ros.protocol.switch_round import SwitchResult, SwitchRound

#: Wall period of the start-up poll and of the switch timeout check, s.
TICK_S = 0.02



class SwitchingNode(Node):
    """Parameter-service switching of the biobots (see the module docstring).

    Subclasses implement :meth:`on_ready` (start-up done), :meth:`on_switched`
    (a switch is complete) and may override :meth:`on_clock` and :meth:`on_tick`.

    Attributes:
        biobots: node names of the biobots.
        results: one :class:`SwitchResult` per phase started so far.
        current: index of the current phase (None before phase 0 is switched).
        finished: True once the final ``finished`` message is published.
        published: every ControllerPhase message published, in order.
        t_sim: the sim time acted on, s (the newest admitted ``/clock``: :attr:`sim_clock`).
        error: the exception that stopped the node (None while all is well).
    """

    def __init__(self, *, context=None, parameter_overrides=None) -> None:
        t_init = time.monotonic()
        super().__init__("controller", context=context, parameter_overrides=parameter_overrides)
        if "use_sim_time" not in self._parameter_overrides:
            self.set_parameters([Parameter("use_sim_time", Parameter.Type.BOOL, True)])
        p = self.declare_parameter
        biobots = p("biobots", Parameter.Type.STRING_ARRAY, read_only("biobot node names")).value
        agents = int(p("agents", 0, read_only("number of biobots biobot_000.. (if biobots is empty)")).value)
        self.startup_timeout = float(p("startup_timeout", ROS.controller_startup_timeout,
                                       read_only("wall s to wait for the biobots")).value)
        self.switch_timeout = float(p("switch_timeout", ROS.switch_timeout,
                                      read_only("wall s per switch before a biobot fails")).value)
        self.request_timeout = float(p("request_timeout", ROS.request_timeout,
                                       read_only("wall s before a request is re-sent")).value)
        self.exit_when_finished = bool(p("exit_when_finished", False, read_only("main() returns when finished")).value)
        self.min_phase_subscribers = int(p("min_phase_subscribers", 0,
                                           read_only("readers of /controller/phase to wait for before phase 0")).value)
        self.timing_file = str(p("timing_file", "", read_only("write the start-up times as JSON here ('' = none)")).value)
        self.clock_hold = bool(p("clock_hold", False, read_only(
            "the emulator holds at each phase end: drop sim times past it, confirm /clock by /swarm/status")).value)
        if not (self.startup_timeout >= 0 and self.switch_timeout > 0 and self.request_timeout > 0):
            raise ValueError(f"bad controller parameters: startup_timeout={self.startup_timeout} (>= 0), "
                             f"switch_timeout={self.switch_timeout} (> 0), request_timeout="
                             f"{self.request_timeout} (> 0)")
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
        # one client per biobot: set_parameters is the only parameter service this node calls
        self._param_clients = {name: self.create_client(SetParameters, f"{name}/set_parameters",
                                                        qos_profile=qos_profile_services_default)
                               for name in self.biobots}
        #: start-up times, ``time.monotonic()`` s (``timing_file``)
        self.timing: dict[str, float | None] = {"init": t_init, "clients_created": time.monotonic(),
                                                "services_ready": None, "readers_ready": None,
                                                "phase0_published": None}
        self._checking = False
        self._ready: set[str] = set()
        self._started = False
        self._startup_deadline: float | None = None
        self._switch: SwitchResult | None = None
        self._round: SwitchRound | None = None
        self._pub = self.create_publisher(ControllerPhase, ROS.phase_topic, phase_qos())
        self.sim_clock = SimClockInput(self, self.clock_hold, self.clock_limit, self._on_time)
        self._tick_timer = self.create_timer(TICK_S, self._tick, clock=RclClock(clock_type=ClockType.STEADY_TIME))
        freeze_use_sim_time(self)

    @property
    def ready(self) -> frozenset[str]:
        """The biobots whose ``set_parameters`` service was found at start-up."""
        return frozenset(self._ready)

    # ------------------------------------------------------------ subclass hooks
    def on_ready(self) -> None:
        """Start-up is over (every biobot found, or ``startup_timeout`` passed): switch phase 0."""
        raise NotImplementedError

    def on_switched(self, sw: SwitchResult) -> None:
        """Switch ``sw`` is complete (``current`` is its index): publish, go on."""
        raise NotImplementedError

    def on_clock(self) -> None:
        """A new ``/clock`` (``t_sim``) arrived (not during start-up)."""

    def on_tick(self, now: float) -> None:
        """Every ``TICK_S`` wall s after start-up, ``now`` = ``time.monotonic()``."""

    def fail(self, exc: Exception) -> None:
        """Stop the node on ``exc``: kept in ``error`` (``main`` exits 1) and logged."""
        if self.error is None:
            self.error = exc
        self.get_logger().error(f"controller failed: {exc}")

    # ------------------------------------------------------------- start-up
    def _tick(self) -> None:
        try:
            now = time.monotonic()
            if not self._started:
                self._poll_startup(now)
            elif self._switch is not None:
                self._check_switch(now)
            elif self.error is None:
                self.on_tick(now)
        except Exception as exc:  # an exception would be swallowed by the executor: keep and log it
            self.fail(exc)

    def _poll_startup(self, now: float) -> None:
        if self._startup_deadline is None:
            self._startup_deadline = now + self.startup_timeout
        if len(self._ready) < len(self.biobots):
            # in name order, up to the first one not ready (the emulator creates them in that order; each
            # service_is_ready walks the whole graph cache, on the cores the biobots are being created on);
            # all of them at the deadline, so the error names exactly the missing ones
            full = now >= self._startup_deadline
            for name, client in self._param_clients.items():
                if name in self._ready:
                    continue
                if client.service_is_ready():
                    self._ready.add(name)
                elif not full:
                    break
            if len(self._ready) == len(self.biobots):
                self.timing["services_ready"] = time.monotonic()
        missing = [n for n in self.biobots if n not in self._ready]
        readers = self._pub.get_subscription_count()
        if readers >= self.min_phase_subscribers and self.timing["readers_ready"] is None:
            self.timing["readers_ready"] = time.monotonic()
        if (missing or readers < self.min_phase_subscribers) and now < self._startup_deadline:
            return
        if readers < self.min_phase_subscribers:
            self.get_logger().error(
                f"only {readers} of {self.min_phase_subscribers} readers of {ROS.phase_topic} after "
                f"{self.startup_timeout:g} s; starting anyway (a late reader misses the phases before it)")
        if missing:
            self.get_logger().error(
                f"{len(missing)} of {len(self.biobots)} biobots have no set_parameters service after "
                f"{self.startup_timeout:g} s: {', '.join(missing)}; starting anyway (they count as failed "
                "unless they answer)")
        else:
            self.get_logger().info(f"all {len(self.biobots)} biobots are up "
                                   f"({now - (self.timing['clients_created'] or now):.2f} s after the clients were "
                                   "created)")
        self._started = True
        self.on_ready()

    # ------------------------------------------------------------ switching
    def switch(self, index: int, phase: Phase) -> None:
        """Set every biobot's tau_exit to ``phase.tau_exit``; :meth:`on_switched` when all answered or timed out
        (:class:`~swarm_topo_ros.protocol.switch_round.SwitchRound`: re-sends and give-ups)."""
        self._switch = SwitchResult(index, phase, self.t_sim)
        self._checking = True  # no done callback may judge the switch before every request is out
        try:
            self._round = SwitchRound(self.biobots, time.monotonic(), lambda name: self._send(name, phase.tau_exit),
                                      self._refusal, self.request_timeout, self.switch_timeout)
        finally:
            self._checking = False
        self._check_switch(self._round.started)

    @property
    def switching(self) -> bool:
        """True while a switch is in flight."""
        return self._switch is not None

    def _send(self, name: str, tau_exit: float):
        request = SetParameters.Request(
            parameters=[Parameter("tau_exit", Parameter.Type.DOUBLE, float(tau_exit)).to_parameter_msg()])
        fut = self._param_clients[name].call_async(request)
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
            self.fail(exc)

    def _check_switch(self, now: float) -> None:
        if self._checking or self._round is None:
            return
        self._checking = True
        try:
            complete = self._round.poll(now)
        finally:
            self._checking = False
        if self._switch is not None and complete:
            self._finish_switch(now)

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
        sw, rnd = self._switch, self._round
        assert sw is not None and rnd is not None
        self._switch = self._round = None
        sw.wall_s = now - rnd.started
        sw.switched, sw.failed = sorted(rnd.switched), dict(rnd.failed)
        self.results.append(sw)
        self.current = sw.index
        ph = sw.phase
        if sw.failed:
            self.get_logger().error(
                f"phase {ph.name} ({ph.motion}, tau_exit {ph.tau_exit:g} s): {sw.n_failed} of {len(self.biobots)} "
                "biobots did not switch: " + "; ".join(f"{n}: {why}" for n, why in sorted(sw.failed.items())))
        self.get_logger().info(
            f"phase {ph.name} ({ph.motion}, tau_exit {ph.tau_exit:g} s) started at sim t = {sw.t_sim:g} s: "
            f"{sw.n_switched} switched, {sw.n_failed} failed, in {sw.wall_s:.3f} s")
        self.on_switched(sw)

    def publish_phase(self, sw: SwitchResult, *, finished: bool = False, t_end: float | None = None) -> ControllerPhase:
        """Publish phase ``sw`` (``t_end`` s overrides ``sw.phase.t_end``, e.g. a provisional end)."""
        ph = sw.phase
        msg = ControllerPhase(
            header=Header(stamp=seconds_to_time(self.t_sim)),
            index=sw.index, name=ph.name, motion=ph.motion, tau_exit=float(ph.tau_exit),
            t_start=float(ph.t_start), t_end=float(ph.t_end if t_end is None else t_end),
            n_switched=sw.n_switched, n_failed=sw.n_failed, finished=finished)
        self._pub.publish(msg)
        self.published.append(msg)
        if self.timing["phase0_published"] is None or finished:
            if self.timing["phase0_published"] is None:
                self.timing["phase0_published"] = time.monotonic()
            write_timing_file(self.timing_file, self, {"biobots": len(self.biobots), **self.timing,
                                                       "clock_dropped": self.sim_clock.dropped})
        return msg

    # ---------------------------------------------------------------- clock
    def clock_limit(self) -> float | None:
        """The latest sim time the emulator can have reached, s: the published phase's ``t_end`` (None before
        the first phase, inf after the last; :mod:`~swarm_topo_ros.nodes.sim_clock`)."""
        if not self.published:
            return self.first_phase_start()
        last = self.published[-1]
        return float("inf") if last.finished else float(last.t_end)

    def first_phase_start(self) -> float | None:
        """Sim time of the first phase's start, s, if known before it is published (None: not known)."""
        return None

    def _on_time(self, t: float) -> None:
        try:
            self.t_sim = t
            if self._started and self.error is None:
                self.on_clock()
        except Exception as exc:
            self.fail(exc)


def controller_main(cls, args=None) -> int:
    """Console-script body of a controller node class: spin until SIGINT/SIGTERM, finished, or an error (exit 1)."""
    import rclpy

    from swarm_topo_ros.nodes.node_main import node_main

    def spin(node, executor, stop) -> int:
        # spin_once loop: EventsExecutor.spin() and spin_until_future_complete without a
        # timeout hung at 100% CPU and ignored SIGTERM with the pip-installed rclpy 7.1 when the future
        # was completed from a subscription callback; a spin_once loop with a timeout works.
        while not stop() and rclpy.ok(context=node.context) and node.error is None:
            executor.spin_once(timeout_sec=0.2)
            if node.exit_when_finished and node.finished:
                break
        return 1 if node.error is not None else 0

    return node_main("controller", cls, spin, args)
