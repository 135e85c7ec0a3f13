"""The emulator node: the physical world of the swarm, its clock, and its N biobot nodes.

``EmulatorNode`` ("emulator") owns the :class:`~swarm_topo_ros.sim.motion.Swarm`
and the :class:`~swarm_topo_ros.sim.encounters.EncounterDetector`; positions
never leave it.  It creates one :class:`~swarm_topo_ros.nodes.biobot.BiobotNode`
per agent (same process, same executor) and, per step of ``dt`` s:

1. steps the world; for each contact onset ``(i, j)`` biobot ``i`` publishes
   the tag ``(t, i -> j)`` and biobot ``j`` the tag ``(t, j -> i)``, stamped
   with the sim time ``t``;
2. publishes ``/clock`` (rosgraph_msgs/Clock) = ``t``;
3. publishes ``SwarmStatus(stamp=t, tags_published=cumulative, n_agents, hold_until)``.

It honours the holds of ``docs/ros_graph.md`` (``controller_hold``,
``max_lead``, ``recorder_hold``, ``min_tag_subscribers``, ``duration``:
:mod:`swarm_topo_ros.protocol.hold_gate`), paces sim time at
``realtime_factor`` x wall time (0 = as fast as possible;
:mod:`~swarm_topo_ros.nodes.step_chain`), and serves the biobots' parameter
services between steps (so a ``tau_exit`` change applies between two steps,
never inside one; the exit-time draws of a switch are taken in agent order
before the next step, whatever order the requests came in:
:mod:`swarm_topo_ros.protocol.tau_queue`).

The emulator IS the clock: its own loop runs on wall time; only its
messages carry sim time.  Run it on ONE single-threaded executor
(``rclpy.experimental.EventsExecutor`` in :func:`main`): the world is not
locked, parameter callbacks and stepping must not run concurrently.

Parameters (all read-only after start): see :mod:`swarm_topo_ros.nodes.emulator_params`.
"""
from __future__ import annotations

import math
import time
from dataclasses import replace

from rclpy.duration import Duration
from rclpy.node import Node
from rosgraph_msgs.msg import Clock

from swarm_topo_msgs.msg import Barcode, ControllerPhase, RecorderStatus, SwarmStatus
from swarm_topo_ros.defaults import ENCOUNTER, INIT, MOTION, ROS
from swarm_topo_ros.nodes.biobot import BiobotNode
from swarm_topo_ros.nodes.convert import ns_to_time, time_to_seconds
from swarm_topo_ros.nodes.emulator_params import declare_emulator_params
from swarm_topo_ros.nodes.ground_truth import GroundTruthPublisher
from swarm_topo_ros.nodes.ground_truth_markers import GroundTruthMarkers
from swarm_topo_ros.nodes.params import freeze_use_sim_time
from swarm_topo_ros.nodes.qos import barcode_qos, clock_qos, phase_qos, recorder_status_qos, status_qos
from swarm_topo_ros.nodes.step_chain import StepChain
from swarm_topo_ros.nodes.timing_file import write_timing_file
from swarm_topo_ros.protocol.hold_gate import HoldGate, SubscriberGate
from swarm_topo_ros.protocol.tau_queue import TauExitQueue
from swarm_topo_ros.sim.arena import load_arena
from swarm_topo_ros.sim.encounters import EncounterDetector, tags_by_observer
from swarm_topo_ros.sim.motion import Swarm, validate_tau_exit
from swarm_topo_ros.timebase import TIME_TOL, seconds_to_ns


class EmulatorNode(Node):
    """The world, the clock and the biobots.

    Use: ``emu.run(executor)`` after adding :meth:`all_nodes` to one
    ``EventsExecutor`` (or ``emu.start(executor)`` and spin it yourself).

    Args:
        context: rclpy context (default: the global one); the biobots share it.
        parameter_overrides: list of ``rclpy.parameter.Parameter`` (see the module docstring).
        biobot_parameter_services: start the biobots' parameter services (the
            controller needs them; False only for benchmarks of the bare graph).

    Attributes:
        swarm, detector: the world.
        biobots: the N biobot nodes (add them to the executor with :meth:`all_nodes`).
        tags_published: cumulative tags published by all biobots.
        steps: steps taken.
        done: True once ``duration`` is reached.
        biobot_creation_s: wall s it took to create the biobot nodes.
        timing: ``time.monotonic()`` s of the start-up stages and of the stepping: ``init``
            (constructor entered), ``created`` (biobots created), ``matched`` (the tag and status
            subscribers of ``min_tag_subscribers`` / ``min_status_subscribers`` matched),
            ``settled`` (``match_settle`` later), ``first_phase`` (first ``/controller/phase``
            received), ``first_step_start`` / ``first_step_end`` (the first step),
            ``last_step_end``; None until it happened.
    """

    def __init__(self, *, context=None, parameter_overrides=None, biobot_parameter_services: bool = True,
                 biobot_type_description_service: bool = False) -> None:
        self.timing: dict[str, float | None] = dict.fromkeys(
            ("init", "created", "matched", "settled", "first_phase", "first_step_start", "first_step_end",
             "last_step_end"))
        self.timing["init"] = time.monotonic()
        super().__init__("emulator", context=context, parameter_overrides=parameter_overrides)
        cfg = self.params = declare_emulator_params(self)
        self.realtime_factor, self.log_period, self.timing_file = cfg.realtime_factor, cfg.log_period, cfg.timing_file
        n = cfg.agents
        self.swarm = Swarm(load_arena(cfg.arena), n, replace(MOTION, tau_exit=validate_tau_exit(cfg.tau_exit),
                                                             dt=cfg.dt), replace(INIT, mode=cfg.init), seed=cfg.seed)
        self.detector = EncounterDetector(n, ENCOUNTER)
        self.detector.update(self.swarm.t, self.swarm.pos)  # contacts at t0 are not onsets
        tic = time.perf_counter()
        self.tau_queue = TauExitQueue()  # tau_exit switches whose exit draws are due before the next step
        self.biobots = [BiobotNode(self.swarm, i, context=context, start_parameter_services=biobot_parameter_services,
                                   apply_tau_exit=self._queue_tau_exit, tag_auth=cfg.tag_auth,
                                   type_description_service=biobot_type_description_service)
                        for i in range(n)]
        self.biobot_creation_s = time.perf_counter() - tic
        self.timing["created"] = time.monotonic()
        self.tags_published = 0
        self.steps = 0
        self.gate = HoldGate(cfg.duration, cfg.controller_hold, cfg.max_lead, t0=self.swarm.t,
                             recorder_hold=cfg.recorder_hold)
        self.subscribers = SubscriberGate(cfg.min_tag_subscribers, cfg.min_status_subscribers, cfg.match_settle)
        self._next_log = self.log_period
        pace = self.swarm.params.dt / self.realtime_factor if self.realtime_factor > 0 else None
        self._stepper = StepChain(self, self._try_step, finished=lambda: self.done, on_poll=self._heartbeat,
                                  pace_s=pace)
        self._last_reason: str | None = None
        self._last_heartbeat = time.perf_counter()
        self._wall0 = time.perf_counter()
        self.error: Exception | None = None
        self._clock_pub = self.create_publisher(Clock, ROS.clock_topic, clock_qos())
        self._status_pub = self.create_publisher(SwarmStatus, ROS.status_topic, status_qos())
        self._ground_truth = GroundTruthPublisher(self, cfg.ground_truth_period) if cfg.ground_truth_period > 0 else None
        self._viewer = GroundTruthMarkers(self, self.swarm.arena) if cfg.publish_ground_truth else None
        if self._ground_truth:
            sampled = self._ground_truth.maybe_publish(self.swarm.t, self.swarm.pos)
            if self._viewer is not None:
                self._viewer.update(self.swarm.t, self.swarm, None, sampled)
        self.create_subscription(ControllerPhase, ROS.phase_topic, self._on_phase, phase_qos())
        self.create_subscription(Barcode, ROS.barcode_topic, self._on_barcode, barcode_qos())
        if cfg.recorder_hold:
            self.create_subscription(RecorderStatus, ROS.recorder_status_topic, self._on_recorder,
                                     recorder_status_qos())
        freeze_use_sim_time(self)
        self.get_logger().info(
            f"{n} biobots on {self.swarm.arena.name} (seed {cfg.seed}, tau_exit {cfg.tau_exit} s, dt {cfg.dt} s) "
            f"created in {self.biobot_creation_s:.2f} s; duration {self.duration} s, realtime_factor "
            f"{self.realtime_factor}, controller_hold {cfg.controller_hold}, max_lead {cfg.max_lead} s, "
            f"recorder_hold {cfg.recorder_hold}, "
            f"min_tag_subscribers {cfg.min_tag_subscribers}")

    # ------------------------------------------------------------ the holds
    @property
    def done(self) -> bool:
        """True once ``duration`` is reached (or a step failed)."""
        return self.gate.done

    @done.setter
    def done(self, value: bool) -> None:
        self.gate.done = bool(value)

    @property
    def duration(self) -> float:
        """Sim time the run stops at, s (a ``finished`` phase under ``controller_hold`` may shorten it)."""
        return self.gate.duration

    @property
    def t(self) -> float:
        """Sim time, s."""
        return self.swarm.t

    def hold_until(self) -> float:
        """Sim time (s) the emulator will not pass until released (inf if no hold)."""
        return self.gate.hold_until(self.swarm.t)

    def blocked(self) -> str | None:
        """Why the next step cannot be taken now (None if it can)."""
        if self.gate.done:
            return "duration reached"
        if not self.subscribers.ok:
            reason = self.subscribers.check(
                time.monotonic(), lambda: min(b.tag_publisher.get_subscription_count() for b in self.biobots),
                self._status_pub.get_subscription_count)
            self.timing["matched"] = self.subscribers.matched_at
            self.timing["settled"] = self.subscribers.settled_at
            if reason is not None:
                return reason
        return self.gate.blocked(self.swarm.t, self.swarm.params.dt, self.tags_published)

    # --------------------------------------------------------------- inputs
    def _on_phase(self, msg: ControllerPhase) -> None:
        if self.timing["first_phase"] is None:
            self.timing["first_phase"] = time.monotonic()
        self.gate.on_phase(float(msg.t_end), bool(msg.finished), self.swarm.t)
        self._kick()

    def _queue_tau_exit(self, index: int, value: float) -> None:
        """A biobot's new tau_exit (s): visible at once, its exit-time draw taken before the next step
        (:class:`~swarm_topo_ros.protocol.tau_queue.TauExitQueue`)."""
        if self.tau_queue.request(index, value, float(self.swarm.tau_exit[index])):
            self.swarm.tau_exit[index] = float(value)

    def _apply_pending_tau(self) -> None:
        for agents, value in self.tau_queue.drain():
            self.swarm.set_tau_exit(agents, value)

    def _on_barcode(self, msg: Barcode) -> None:
        if self.gate.on_barcode(float(msg.window_end)):
            self._kick()

    def _on_recorder(self, msg: RecorderStatus) -> None:
        self.gate.on_recorder(time_to_seconds(msg.stamp), int(msg.tags_recorded))
        self._kick()

    # ----------------------------------------------------------------- step
    def publish_status(self) -> None:
        """Publish /clock and the SwarmStatus for the current sim time."""
        stamp = ns_to_time(seconds_to_ns(self.swarm.t))
        self._clock_pub.publish(Clock(clock=stamp))
        self._status_pub.publish(SwarmStatus(stamp=stamp, tags_published=self.tags_published,
                                             n_agents=self.swarm.n, hold_until=float(self.hold_until())))

    def step_once(self) -> int:
        """Advance the world one step, publish its tags, the clock and the status; returns the step's tags."""
        first = self.steps == 0
        if first:
            self.timing["first_step_start"] = time.monotonic()
        if self.tau_queue:
            self._apply_pending_tau()
        self.swarm.step()
        self.steps += 1
        t = self.swarm.t
        t_ns = seconds_to_ns(t)
        pairs = self.detector.update(t, self.swarm.pos)
        n = sum(self.biobots[i].publish_tags(t_ns, others) for i, others in tags_by_observer(pairs).items())
        self.tags_published += n
        self.publish_status()
        if self._ground_truth:
            sampled = self._ground_truth.maybe_publish(t, self.swarm.pos)
            if self._viewer is not None:
                self._viewer.update(t, self.swarm, pairs, sampled)
        self.gate.after_step(t)
        self.timing["last_step_end"] = time.monotonic()
        if first:
            self.timing["first_step_end"] = self.timing["last_step_end"]
            self.write_timing()
        elif self.done:
            self.write_timing()
        if t + TIME_TOL >= self._next_log:
            self._log_progress()
            while self._next_log <= t + TIME_TOL:
                self._next_log += self.log_period
        return n

    def _log_progress(self) -> None:
        wall = time.perf_counter() - self._wall0
        rate = self.swarm.t / wall if wall > 0 else math.inf
        self.get_logger().info(f"sim t = {self.swarm.t:.1f} s, {self.tags_published} tags, "
                               f"{rate:.1f} sim s per wall s")

    def write_timing(self) -> None:
        """Write :attr:`timing` (and the step count, sim time) to ``timing_file`` if one is set."""
        write_timing_file(self.timing_file, self, {
            "agents": self.swarm.n, "biobot_creation_s": self.biobot_creation_s, "steps": self.steps,
            "sim_time_s": self.swarm.t, **self.timing})

    def all_nodes(self) -> list[Node]:
        """This node and its biobots (add them all to one executor)."""
        return [self, *self.biobots]

    def start(self, executor) -> None:
        """Start stepping inside ``executor`` (call once; then spin the executor): each step is a task queued
        behind every waiting event, paced at ``realtime_factor`` if > 0 (:class:`~.step_chain.StepChain`)."""
        self._wall0 = time.perf_counter()
        self.publish_status()
        self._stepper.start(executor)

    def _kick(self) -> None:
        self._stepper.kick()

    def _heartbeat(self) -> None:
        if time.perf_counter() - self._last_heartbeat > ROS.status_heartbeat_period:  # late joiners learn the time
            self.publish_status()
            self._last_heartbeat = time.perf_counter()

    def _try_step(self) -> bool:
        """One step if no hold blocks it; False if blocked (or failed)."""
        try:
            reason = self.blocked()
            if reason is not None:
                if reason != self._last_reason:
                    self.get_logger().info(f"sim t = {self.swarm.t:.1f} s: {reason}")
                    self._last_reason = reason
                return False
            self._last_reason = None
            self.step_once()
            self._last_heartbeat = time.perf_counter()
            return True
        except Exception as exc:  # surfaced by run(); never lost inside a task
            self.error = exc
            self.done = True
            return False

    def run(self, executor, *, wall_timeout: float | None = None, flush_timeout: float = ROS.emulator_flush_timeout,
            should_stop=None) -> bool:
        """Spin ``executor`` until ``duration`` (True), shutdown, ``should_stop()`` or ``wall_timeout`` s (False).

        Every node in ``executor`` (this one, the biobots, any other) is
        served between steps.  At the end waits up to ``flush_timeout`` s for
        the subscribers to acknowledge every tag and status, and with
        ``recorder_hold`` up to ``ROS.recorder_end_timeout`` s for the
        recorder to hold the last tag (a writer that exits takes the tags
        no reader has yet with it).
        """
        self.start(executor)
        deadline = None if wall_timeout is None else time.perf_counter() + wall_timeout
        while self.context.ok() and not self.done and not (should_stop is not None and should_stop()):
            if deadline is not None and time.perf_counter() > deadline:
                break
            executor.spin_once(timeout_sec=0.1)
        if self.steps and not self.done:
            self.write_timing()  # stopped early: the stepping so far
        if self.error is not None:
            raise RuntimeError(f"emulator step failed at t = {self.swarm.t} s") from self.error
        if self.done:
            self._log_progress()
            self.get_logger().info(f"duration {self.duration} s reached after {self.steps} steps")
            self.flush(executor, flush_timeout)
            self.wait_for_recorder(executor, ROS.recorder_end_timeout, should_stop)
        return self.done

    def wait_for_recorder(self, executor, timeout: float, should_stop=None) -> bool:
        """With ``recorder_hold``: serve callbacks until the recorder's bag holds every published tag
        (True), or ``timeout`` wall s (False, logged with what the bag lacks)."""
        end = time.perf_counter() + timeout
        while (behind := self.gate.recorder_behind(self.swarm.t, self.tags_published)) is not None:
            if time.perf_counter() > end or not self.context.ok() or (should_stop is not None and should_stop()):
                self.get_logger().warning(f"run over, but {behind} after {timeout:g} s")
                return False
            executor.spin_once(timeout_sec=0.05)
        return True

    def flush(self, executor, timeout: float = ROS.emulator_flush_timeout) -> bool:
        """Serve callbacks until every published tag and status is acknowledged (or ``timeout`` s)."""
        end = time.perf_counter() + timeout
        pubs = [self._status_pub] + [b.tag_publisher for b in self.biobots]
        while time.perf_counter() < end and self.context.ok():
            executor.spin_once(timeout_sec=0.01)
            if all(p.wait_for_all_acked(Duration(seconds=0)) for p in pubs):
                return True
        return False

    def destroy_node(self) -> None:
        for b in self.biobots:
            b.destroy_node()
        self.biobots = []
        super().destroy_node()


def main(args=None) -> int:
    """``emulator`` console script: run the world until ``duration`` (exit 0) or SIGINT/SIGTERM.

    Its process matches no endpoint of its own (:mod:`swarm_topo_ros.fastdds_profile`: the biobots are
    created about 3x faster), unless a Fast DDS profile file is configured.
    """
    from swarm_topo_ros.fastdds_profile import ensure_profile
    from swarm_topo_ros.nodes.node_main import node_main

    ensure_profile(ignore_local_endpoints=True)

    def spin(node, executor, stop) -> int:
        node.run(executor, should_stop=stop)
        return 0

    return node_main("emulator", EmulatorNode, spin, args)


if __name__ == "__main__":
    raise SystemExit(main())
