"""The switcher both controllers hold: every biobot's ``tau_exit`` through its parameter service.

:class:`BiobotSwitcher` knows no schedule and no policy; the controller node
that holds it decides *what* to switch *when*.  It does:

1. start-up: wait (up to ``startup_timeout`` wall s) for the
   ``set_parameters`` service of every biobot, naming the ones that did not
   appear, and for ``min_phase_subscribers`` matched readers of
   ``/controller/phase``; then ``on_ready()``.  One plain service client
   (``rcl_interfaces/srv/SetParameters`` on ``<biobot>/set_parameters``) per
   biobot, the only service a controller calls (an ``AsyncParameterClient``
   made six per biobot: 1500 clients for 250 biobots, whose discovery took
   about 11 s of each run); all are waited for at once: each wall-clock tick
   polls ``service_is_ready`` in name order up to the first client not ready
   yet (one call walks the whole graph cache);
2. :meth:`BiobotSwitcher.switch` (index, phase): set ``tau_exit`` on EVERY
   biobot, all requests in flight at once; a request not answered within
   ``request_timeout`` wall s is sent again (setting a value is idempotent:
   with Fast DDS the first response of a just-discovered client can be lost)
   until ``switch_timeout`` wall s have passed
   (:class:`~swarm_topo_ros.protocol.switch_round.SwitchRound`); then
   ``on_switched(result)`` (an error is logged naming each biobot that
   refused, with its reason, or did not answer).

With ``created_tau_exit`` (the value the biobots were created with; the launcher
knows it, as it starts the emulator with the first phase's) start-up waits
only for the phase readers, a switch to that value before any other is
complete at once without a request (every biobot already runs it), and the
services are waited for in the background: the first switch that changes the
value starts its requests once every service is ready or ``startup_timeout``
has passed (the emulator holds at the phase end meanwhile).  Start-up is then
not held up by the discovery of 250 services (1-4 s).

Timeouts are on the steady (wall) clock: sim time stands still while the
emulator waits.  Nothing blocks the executor: futures are completed by the
executor and inspected in callbacks and in :meth:`BiobotSwitcher.tick`,
which the node calls every ``TICK_S`` wall s.
"""
from __future__ import annotations

import time
from collections.abc import Callable

from rcl_interfaces.srv import SetParameters
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_services_default

from swarm_topo_ros.defaults import ROS, Phase
from swarm_topo_ros.protocol.switch_round import SwitchResult, SwitchRound

__all__ = ["BiobotSwitcher"]


class BiobotSwitcher:
    """Parameter-service switching of the biobots (see the module docstring).

    Args:
        node: the controller node (its clients, logger).
        biobots: node names of the biobots.
        startup_timeout, switch_timeout, request_timeout: wall s.
        phase_readers: the number of matched readers of ``/controller/phase`` now.
        min_phase_readers: readers to wait for before ``on_ready``.
        on_ready: called once start-up is over.
        on_switched: called with each switch's :class:`SwitchResult` when it is complete.
        on_error: called with an exception raised in a future's callback.
        created_tau_exit: the biobots' tau_exit at their creation, s, if known (None: not known; see the
            module docstring).

    Attributes:
        biobots: node names of the biobots.
        results: one :class:`SwitchResult` per switch so far.
        current: index of the latest completed switch (None before one).
        started: start-up is over.
        timing: ``time.monotonic()`` s of ``clients_created``, ``services_ready``, ``readers_ready``.
    """

    def __init__(self, node: Node, biobots: list[str], *, startup_timeout: float, switch_timeout: float,
                 request_timeout: float, phase_readers: Callable[[], int], min_phase_readers: int,
                 on_ready: Callable[[], None], on_switched: Callable[[SwitchResult], None],
                 on_error: Callable[[Exception], None], created_tau_exit: float | None = None) -> None:
        self.node = node
        self.biobots = list(biobots)
        self.startup_timeout, self.switch_timeout, self.request_timeout = startup_timeout, switch_timeout, \
            request_timeout
        self._phase_readers, self.min_phase_readers = phase_readers, int(min_phase_readers)
        self._on_ready, self._on_switched, self._on_error = on_ready, on_switched, on_error
        self.results: list[SwitchResult] = []
        self.current: int | None = None
        self.started = False
        # one client per biobot: set_parameters is the only parameter service a controller calls
        self._clients = {name: node.create_client(SetParameters, f"{name}/set_parameters",
                                                  qos_profile=qos_profile_services_default) for name in self.biobots}
        self.timing: dict[str, float | None] = {"clients_created": time.monotonic(), "services_ready": None,
                                                "readers_ready": None}
        self._ready: set[str] = set()
        self._deadline: float | None = None
        self._checking = False
        self._switch: SwitchResult | None = None
        self._round: SwitchRound | None = None
        self.created_tau_exit = None if created_tau_exit is None else float(created_tau_exit)
        self._services_done = False  # every service found, or the start-up deadline passed (and reported)

    @property
    def ready(self) -> frozenset[str]:
        """The biobots whose ``set_parameters`` service was found (at start-up, or by the first switch)."""
        return frozenset(self._ready)

    @property
    def switching(self) -> bool:
        """True while a switch is in flight."""
        return self._switch is not None

    def tick(self, now: float) -> bool:
        """Poll start-up or the switch in flight; True when started and idle (the node's own tick may run)."""
        if not self.started:
            self._poll_startup(now)
            return False
        if not self._services_done:
            self._poll_services(now)
        if self._switch is not None:
            if self._round is None and self._services_done:
                self._start_round(self._switch.phase)
            self._check(now)
            return False
        return True

    # ------------------------------------------------------------- start-up
    def _poll_startup(self, now: float) -> None:
        if self._deadline is None:
            self._deadline = now + self.startup_timeout
        services = self._poll_services(now) if self.created_tau_exit is None else True
        readers = self._phase_readers()
        if readers >= self.min_phase_readers and self.timing["readers_ready"] is None:
            self.timing["readers_ready"] = time.monotonic()
        if (not services or readers < self.min_phase_readers) and now < self._deadline:
            return
        if readers < self.min_phase_readers:
            self.node.get_logger().error(
                f"only {readers} of {self.min_phase_readers} readers of {ROS.phase_topic} after "
                f"{self.startup_timeout:g} s; starting anyway (a late reader misses the phases before it)")
        self.started = True
        self._on_ready()

    def _poll_services(self, now: float) -> bool:
        """Look for the biobots' services (once the deadline passes, report the missing ones); True when done."""
        if self._services_done:
            return True
        assert self._deadline is not None
        if len(self._ready) < len(self.biobots):
            # in name order, up to the first one not ready (the emulator creates them in that order; each
            # service_is_ready walks the whole graph cache, on the cores the biobots are being created on);
            # all of them at the deadline, so the error names exactly the missing ones
            full = now >= self._deadline
            for name, client in self._clients.items():
                if name in self._ready:
                    continue
                if client.service_is_ready():
                    self._ready.add(name)
                elif not full:
                    break
            if len(self._ready) == len(self.biobots):
                self.timing["services_ready"] = time.monotonic()
        missing = [n for n in self.biobots if n not in self._ready]
        if missing and now < self._deadline:
            return False
        log = self.node.get_logger()
        if missing:
            log.error(f"{len(missing)} of {len(self.biobots)} biobots have no set_parameters service after "
                      f"{self.startup_timeout:g} s: {', '.join(missing)}; going on (they count as failed "
                      "unless they answer)")
        else:
            log.info(f"all {len(self.biobots)} biobots are up "
                     f"({now - (self.timing['clients_created'] or now):.2f} s after the clients were created)")
        self._services_done = True
        return True

    # ------------------------------------------------------------ switching
    def switch(self, index: int, phase: Phase, t_sim: float) -> None:
        """Set every biobot's tau_exit to ``phase.tau_exit`` at sim time ``t_sim`` s; ``on_switched`` when all
        answered or timed out."""
        if self.created_tau_exit is not None:
            preset, self.created_tau_exit = self.created_tau_exit, None  # only until the first switch
            if phase.tau_exit == preset:  # every biobot runs it since its creation: no request to make
                now = time.monotonic()
                self._complete(SwitchResult(index, phase, t_sim), now, now, sorted(self.biobots), {},
                               "running it since their creation")
                return
        self._switch = SwitchResult(index, phase, t_sim)
        if self._services_done:
            self._start_round(phase)
        else:
            self.node.get_logger().info(f"phase {phase.name}: waiting for the biobots' services before switching")
        self._check(time.monotonic())

    def _start_round(self, phase: Phase) -> None:
        self._checking = True  # no done callback may judge the switch before every request is out
        try:
            self._round = SwitchRound(self.biobots, time.monotonic(), lambda name: self._send(name, phase.tau_exit),
                                      _refusal, self.request_timeout, self.switch_timeout)
        finally:
            self._checking = False

    def _send(self, name: str, tau_exit: float):
        request = SetParameters.Request(
            parameters=[Parameter("tau_exit", Parameter.Type.DOUBLE, float(tau_exit)).to_parameter_msg()])
        fut = self._clients[name].call_async(request)
        fut.add_done_callback(lambda _f: self._on_done())
        return fut

    def _on_done(self) -> None:
        # A future's done callback can run inside _check itself (cancelling or re-sending a request may
        # invoke it at once): never re-enter.
        if self._checking:
            return
        try:
            if self._switch is not None:
                self._check(time.monotonic())
        except Exception as exc:
            self._on_error(exc)

    def _check(self, now: float) -> None:
        if self._checking or self._round is None:
            return
        self._checking = True
        try:
            complete = self._round.poll(now)
        finally:
            self._checking = False
        if self._switch is not None and complete:
            self._finish(now)

    def _finish(self, now: float) -> None:
        sw, rnd = self._switch, self._round
        assert sw is not None and rnd is not None
        self._switch = self._round = None
        self._complete(sw, now, rnd.started, sorted(rnd.switched), dict(rnd.failed), "switched")

    def _complete(self, sw: SwitchResult, now: float, started: float, switched: list[str], failed: dict[str, str],
                  how: str) -> None:
        sw.wall_s = now - started
        sw.switched, sw.failed = switched, failed
        self.results.append(sw)
        self.current = sw.index
        ph, log = sw.phase, self.node.get_logger()
        if sw.failed:
            log.error(f"phase {ph.name} ({ph.motion}, tau_exit {ph.tau_exit:g} s): {sw.n_failed} of "
                      f"{len(self.biobots)} biobots did not switch: "
                      + "; ".join(f"{n}: {why}" for n, why in sorted(sw.failed.items())))
        log.info(f"phase {ph.name} ({ph.motion}, tau_exit {ph.tau_exit:g} s) started at sim t = {sw.t_sim:g} s: "
                 f"{sw.n_switched} {how}, {sw.n_failed} failed, in {sw.wall_s:.3f} s")
        self._on_switched(sw)


def _refusal(fut) -> str | None:
    """None if the biobot accepted the value, else why not."""
    if fut.cancelled():
        return "request cancelled"
    exc = fut.exception()
    if exc is not None:
        return f"request failed: {exc!r}"
    results = list(getattr(fut.result(), "results", []) or [])
    if len(results) != 1:
        return f"malformed answer ({len(results)} results for 1 parameter)"
    if not results[0].successful:
        return f"refused: {results[0].reason or 'no reason given'}"
    return None
