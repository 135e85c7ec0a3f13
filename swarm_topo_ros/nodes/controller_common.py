"""What both controller nodes share besides the switcher: their parameters, the phase output, ``main``.

- :class:`ControllerNodeBase`: the state both controller nodes share (``cfg``, ``t_sim``, ``finished``,
  ``error``, ``fail``); no hooks: each node wires its own callbacks with :func:`wire_controller`.
- :func:`declare_controller_params` -> :class:`ControllerParams` (read-only after start):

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
    created_tau_exit (double, s): the tau_exit the biobots were created with, if known; nan (default) = not
        known.  A first phase of that value is complete without a request (every biobot runs it), and
        start-up waits only for the phase readers: the biobots' services are waited for (same timeout)
        before the first switch that changes the value, while the emulator holds at the phase end.  The
        launcher sets it (it starts the emulator with the first phase's tau_exit): the discovery of 250
        services (1-4 s) no longer delays the first step.
    timing_file (str): write the start-up times (``time.monotonic()`` s: node created, every
        biobot's service ready, phase readers matched, phase 0 published) and the sim-time stamps
        dropped so far (``clock_dropped``) as JSON to this file when phase 0 is out and again when
        the run is finished; "" = none (default).  The launcher puts them in ``summary.json``.

- :class:`PhaseOutput`: ``ControllerPhase`` on ``/controller/phase`` (reliable,
  transient local, depth 1), every message kept, the timing file, and the
  latest sim time the emulator can have reached (the clock guard's limit).
- :func:`wire_controller`: the switcher, the phase output and the guarded sim clock of a controller node,
  and its tick; :func:`controller_main`: a controller node's console script.

A controller node's callbacks never raise into the executor (which would swallow the exception): an
exception is kept in the node's ``error`` and logged (``fail``), and ``main`` then exits 1.
"""
from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

from rclpy.clock import Clock as RclClock
from rclpy.clock import ClockType
from rclpy.context import Context
from rclpy.node import Node
from rclpy.parameter import Parameter
from std_msgs.msg import Header

from swarm_topo_msgs.msg import ControllerPhase
from swarm_topo_ros.defaults import ROS, biobot_name
from swarm_topo_ros.nodes.biobot_switcher import BiobotSwitcher
from swarm_topo_ros.nodes.convert import seconds_to_time
from swarm_topo_ros.nodes.params import read_only
from swarm_topo_ros.nodes.qos import phase_qos
from swarm_topo_ros.nodes.sim_clock import SimClockInput
from swarm_topo_ros.nodes.timing_file import write_timing_file
from swarm_topo_ros.protocol.switch_round import SwitchResult

__all__ = ["TICK_S", "ControllerParams", "ControllerNodeBase", "declare_controller_params", "PhaseOutput", "Wiring",
           "wire_controller", "controller_main"]

#: Wall period of a controller's tick (start-up poll, switch timeouts, decision timeouts), s.
TICK_S = 0.02


@dataclass(frozen=True)
class ControllerParams:
    """The parameters both controllers take (units as in the module docstring)."""

    biobots: list[str]
    startup_timeout: float
    switch_timeout: float
    request_timeout: float
    exit_when_finished: bool
    min_phase_subscribers: int
    timing_file: str
    clock_hold: bool
    #: The biobots' tau_exit at their creation, s (None: not known); ``BiobotSwitcher``'s ``created_tau_exit``.
    created_tau_exit: float | None = None


def declare_controller_params(node: Node) -> ControllerParams:
    """Declare the shared parameters on ``node`` ("controller"; ``use_sim_time`` true unless overridden);
    their values, or ``ValueError`` naming the bad ones."""
    if "use_sim_time" not in node._parameter_overrides:  # rclpy declares it; a controller runs on sim time
        node.set_parameters([Parameter("use_sim_time", Parameter.Type.BOOL, True)])

    def p(name, default, description):
        return node.declare_parameter(name, default, read_only(description)).value

    biobots = p("biobots", Parameter.Type.STRING_ARRAY, "biobot node names")
    agents = int(p("agents", 0, "number of biobots biobot_000.. (if biobots is empty)"))
    cfg = ControllerParams(
        biobots=[str(b) for b in biobots] if biobots else [biobot_name(i) for i in range(max(agents, 0))],
        startup_timeout=float(p("startup_timeout", ROS.controller_startup_timeout, "wall s to wait for the biobots")),
        switch_timeout=float(p("switch_timeout", ROS.switch_timeout, "wall s per switch before a biobot fails")),
        request_timeout=float(p("request_timeout", ROS.request_timeout, "wall s before a request is re-sent")),
        exit_when_finished=bool(p("exit_when_finished", False, "main() returns when finished")),
        min_phase_subscribers=int(p("min_phase_subscribers", 0,
                                    "readers of /controller/phase to wait for before phase 0")),
        timing_file=str(p("timing_file", "", "write the start-up times as JSON here ('' = none)")),
        clock_hold=bool(p("clock_hold", False, "the emulator holds at each phase end: drop sim times past it, "
                                               "confirm /clock by /swarm/status")),
        created_tau_exit=_known(p("created_tau_exit", math.nan,
                                  "s: the tau_exit the biobots were created with, if known (nan = not known): a "
                                  "first phase of that value needs no request, and start-up does not wait for "
                                  "the biobots' services (they are waited for before the first switch)")))
    if not (cfg.startup_timeout >= 0 and cfg.switch_timeout > 0 and cfg.request_timeout > 0):
        raise ValueError(f"bad controller parameters: startup_timeout={cfg.startup_timeout} (>= 0), "
                         f"switch_timeout={cfg.switch_timeout} (> 0), request_timeout={cfg.request_timeout} (> 0)")
    if not cfg.biobots:
        raise ValueError("controller: no biobots: set the parameter 'biobots' (node names) or 'agents' (count)")
    if len(set(cfg.biobots)) != len(cfg.biobots):
        raise ValueError("controller: duplicate names in 'biobots'")
    return cfg


def _known(value) -> float | None:
    """A double parameter's value, None for nan (not known)."""
    v = float(value)
    return None if math.isnan(v) else v


class ControllerNodeBase(Node):
    """A controller node ("controller"): its shared parameters and state (see the module docstring).

    Args:
        mode: the read-only ``mode`` parameter ("schedule" or "adaptive", for introspection).
        context, parameter_overrides: as for any rclpy node.

    Attributes:
        cfg: the shared :class:`ControllerParams`; t_init: ``time.monotonic()`` s when it was created.
        t_sim: the sim time acted on, s; finished: the final ``finished`` message is out;
        error: the exception that stopped the node (None while all is well).
    """

    def __init__(self, mode: str, *, context: Context | None = None,
                 parameter_overrides: list[Parameter] | None = None) -> None:
        self.t_init = time.monotonic()
        super().__init__("controller", context=context, parameter_overrides=parameter_overrides)
        self.cfg = declare_controller_params(self)
        self.t_sim = 0.0
        self.finished = False
        self.error: Exception | None = None
        self.declare_parameter("mode", mode, read_only(f"controller kind: schedule or adaptive (this node: {mode})"))

    def fail(self, exc: Exception) -> None:
        """Stop the node on ``exc``: kept in ``error`` (``main`` exits 1) and logged."""
        if self.error is None:
            self.error = exc
        self.get_logger().error(f"controller failed: {exc}")


class PhaseOutput:
    """The controller's ``/controller/phase`` writer (see the module docstring).

    Args:
        node: the controller node.
        timing_file: where to write ``timing`` ("" = nowhere).
        timing: the start-up times to write (shared with the node and its switcher).
        extra: ``() -> dict`` of more fields for the timing file (the biobot count, dropped clock stamps).

    Attributes:
        published: every ControllerPhase message published, in order.
    """

    def __init__(self, node: Node, timing_file: str, timing: dict, extra) -> None:
        self.node, self.timing_file, self.timing, self._extra = node, timing_file, timing, extra
        self.published: list[ControllerPhase] = []
        self._pub = node.create_publisher(ControllerPhase, ROS.phase_topic, phase_qos())

    def readers(self) -> int:
        """Matched readers of ``/controller/phase``."""
        return self._pub.get_subscription_count()

    def publish(self, sw: SwitchResult, t_sim: float, *, finished: bool = False,
                t_end: float | None = None) -> ControllerPhase:
        """Publish phase ``sw`` at sim time ``t_sim`` s (``t_end`` s overrides ``sw.phase.t_end``, e.g. a
        provisional end); the timing file is written with phase 0 and with the finished message."""
        ph = sw.phase
        msg = ControllerPhase(
            header=Header(stamp=seconds_to_time(t_sim)),
            index=sw.index, name=ph.name, motion=ph.motion, tau_exit=float(ph.tau_exit),
            t_start=float(ph.t_start), t_end=float(ph.t_end if t_end is None else t_end),
            n_switched=sw.n_switched, n_failed=sw.n_failed, finished=finished)
        self._pub.publish(msg)
        self.published.append(msg)
        if self.timing.get("phase0_published") is None or finished:
            if self.timing.get("phase0_published") is None:
                self.timing["phase0_published"] = time.monotonic()
            write_timing_file(self.timing_file, self.node, {**self._extra(), **self.timing})
        return msg

    def clock_limit(self, first_start: float | None) -> float | None:
        """The latest sim time the emulator can have reached, s: the published phase's ``t_end``
        (``first_start`` before the first phase, inf after the last; :mod:`~swarm_topo_ros.nodes.sim_clock`)."""
        if not self.published:
            return first_start
        last = self.published[-1]
        return float("inf") if last.finished else float(last.t_end)


@dataclass
class Wiring:
    """What :func:`wire_controller` made: the switcher, the phase output and the sim clock."""

    switcher: BiobotSwitcher
    output: PhaseOutput
    sim_clock: SimClockInput


def wire_controller(node, cfg: ControllerParams, t_init: float, *, on_ready: Callable[[], None],
                    on_switched: Callable[[SwitchResult], None], on_clock: Callable[[], None],
                    on_tick: Callable[[float], None], first_start: Callable[[], float | None]) -> Wiring:
    """Give ``node`` (with ``error``, ``fail(exc)``, ``t_sim``) its switcher, phase output and sim clock.

    ``on_ready`` / ``on_switched`` come from the switcher; ``on_clock()`` after each new admitted sim time
    (``node.t_sim``) and ``on_tick(now)`` every ``TICK_S`` wall s, both once start-up is over, idle, and
    only while ``node.error`` is None.  Every callback's exception goes to ``node.fail``.
    """
    timing: dict = {"init": t_init, "phase0_published": None}
    switcher: BiobotSwitcher
    sim_clock: SimClockInput
    # the timing file's extra fields are read when it is written (switcher and clock exist by then)
    output = PhaseOutput(node, cfg.timing_file, timing, lambda: {
        "biobots": len(cfg.biobots), **switcher.timing, "clock_dropped": sim_clock.dropped})
    switcher = BiobotSwitcher(node, cfg.biobots, startup_timeout=cfg.startup_timeout,
                              switch_timeout=cfg.switch_timeout, request_timeout=cfg.request_timeout,
                              phase_readers=output.readers, min_phase_readers=cfg.min_phase_subscribers,
                              on_ready=on_ready, on_switched=on_switched, on_error=node.fail,
                              created_tau_exit=cfg.created_tau_exit)

    def on_time(t: float) -> None:
        try:
            node.t_sim = t
            if switcher.started and node.error is None:
                on_clock()
        except Exception as exc:
            node.fail(exc)

    def tick() -> None:
        try:
            now = time.monotonic()
            if switcher.tick(now) and node.error is None:
                on_tick(now)
        except Exception as exc:  # an exception would be swallowed by the executor: keep and log it
            node.fail(exc)

    sim_clock = SimClockInput(node, cfg.clock_hold, lambda: output.clock_limit(first_start()), on_time)
    node.create_timer(TICK_S, tick, clock=RclClock(clock_type=ClockType.STEADY_TIME))
    return Wiring(switcher, output, sim_clock)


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
            if node.cfg.exit_when_finished and node.finished:
                break
        return 1 if node.error is not None else 0

    return node_main("controller", cls, spin, args)
