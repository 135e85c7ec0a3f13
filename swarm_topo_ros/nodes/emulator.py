"""The emulator node: the physical world of the swarm, its clock, and its N biobot nodes.

``EmulatorNode`` ("emulator") owns the world (:class:`~swarm_topo_ros.protocol.emulated_world.EmulatedWorld`;
positions never leave it) and one :class:`~swarm_topo_ros.nodes.biobot.BiobotNode` per agent (same process,
same executor).  Per step of ``dt`` s it steps the world; for each contact onset ``(i, j)`` biobot ``i``
publishes the tag ``(t, i -> j)`` and biobot ``j`` the tag ``(t, j -> i)``, stamped with the sim time ``t``;
then it publishes ``/clock`` = ``t`` and ``SwarmStatus(stamp=t, tags_published=cumulative, n_agents,
hold_until)``.  It honours the holds of ``docs/ros_graph.md`` (:mod:`~swarm_topo_ros.nodes.emulator_holds`),
paces sim time at ``realtime_factor`` x wall time (0 = as fast as possible; :mod:`~swarm_topo_ros.nodes.step_chain`),
and serves the biobots' parameter services between steps (a ``tau_exit`` change applies between two steps,
never inside one).  The run loop and its end (flush, recorder) are :mod:`~swarm_topo_ros.nodes.emulator_loop`'s.

The emulator IS the clock: only its messages carry sim time.  Run it on ONE single-threaded executor
(``rclpy.experimental.EventsExecutor`` in :func:`main`): the world is not locked.

Parameters (all read-only after start): see :mod:`swarm_topo_ros.nodes.emulator_params`.
"""
from __future__ import annotations

import math
import time

from rclpy.context import Context
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock

from swarm_topo_msgs.msg import SwarmStatus
from swarm_topo_ros.defaults import ROS
from swarm_topo_ros.nodes.biobot import BiobotNode
from swarm_topo_ros.nodes.convert import ns_to_time
from swarm_topo_ros.nodes.emulator_holds import EmulatorHolds
from swarm_topo_ros.nodes.emulator_loop import run_emulator
from swarm_topo_ros.nodes.emulator_params import declare_emulator_params
from swarm_topo_ros.nodes.ground_truth import GroundTruthPublisher
from swarm_topo_ros.nodes.ground_truth_markers import GroundTruthMarkers
from swarm_topo_ros.nodes.params import freeze_use_sim_time
from swarm_topo_ros.nodes.qos import clock_qos, status_qos
from swarm_topo_ros.nodes.step_chain import StepChain
from swarm_topo_ros.nodes.timing_file import write_timing_file
from swarm_topo_ros.protocol.emulated_world import EmulatedWorld
from swarm_topo_ros.protocol.tag_shards import shard_of, tag_topic
from swarm_topo_ros.sim.arena import load_arena
from swarm_topo_ros.sim.encounters import tags_by_observer
from swarm_topo_ros.timebase import TIME_TOL, seconds_to_ns

#: The start-up and stepping stages of :attr:`EmulatorNode.timing`.
TIMING_STAGES = ("init", "created", "matched", "settled", "first_phase", "first_step_start", "first_step_end",
                 "last_step_end")


class EmulatorNode(Node):
    """The world, the clock and the biobots (see the module docstring).

    Use: ``emu.run(executor)`` after adding :meth:`all_nodes` to one ``EventsExecutor`` (or
    ``emu.start(executor)`` and spin it yourself).  ``biobot_parameter_services`` False (benchmarks of the
    bare graph only) leaves out the biobots' parameter services.

    Attributes:
        world: the :class:`EmulatedWorld` (``swarm``: its swarm); biobots: the N biobot nodes.
        tags_published: cumulative tags of all biobots; steps: steps taken; done: ``duration`` reached.
        biobot_creation_s: wall s it took to create the biobot nodes.
        timing: ``time.monotonic()`` s of :data:`TIMING_STAGES` (``matched``: the subscribers of
            ``min_tag_subscribers`` / ``min_status_subscribers`` matched; ``settled``: ``match_settle``
            later); None until it happened.
    """

    def __init__(self, *, context: Context | None = None, parameter_overrides: list[Parameter] | None = None,
                 biobot_parameter_services: bool = True,
                 biobot_type_description_service: bool = False) -> None:
        self.timing: dict[str, float | None] = dict.fromkeys(TIMING_STAGES)
        self.timing["init"] = time.monotonic()
        super().__init__("emulator", context=context, parameter_overrides=parameter_overrides)
        cfg = self.params = declare_emulator_params(self)
        self.realtime_factor, self.log_period, self.timing_file = cfg.realtime_factor, cfg.log_period, cfg.timing_file
        self.world = EmulatedWorld(load_arena(cfg.arena), cfg.agents, tau_exit=cfg.tau_exit, dt=cfg.dt,
                                   init=cfg.init, seed=cfg.seed)
        self.swarm = self.world.swarm
        tic = time.perf_counter()
        k = cfg.tag_shards
        self.biobots = [BiobotNode(self.swarm, i, context=context, start_parameter_services=biobot_parameter_services,
                                   apply_tau_exit=self.world.queue_tau_exit, tag_auth=cfg.tag_auth,
                                   type_description_service=biobot_type_description_service,
                                   tag_topic=tag_topic(shard_of(i, k), k))
                        for i in range(cfg.agents)]
        self.biobot_creation_s = time.perf_counter() - tic
        self.timing["created"] = time.monotonic()
        self.tags_published = 0
        self.holds = EmulatorHolds(self, cfg, lambda: self.swarm.t, lambda: self._stepper.kick())
        self.gate = self.holds.gate
        self._next_log = self.log_period
        pace = self.swarm.params.dt / self.realtime_factor if self.realtime_factor > 0 else None
        self._stepper = StepChain(self, self.step_once, blocked=self.blocked, finished=lambda: self.done,
                                  sim_time=lambda: self.swarm.t, on_error=self._fail, heartbeat=self.publish_status,
                                  heartbeat_s=ROS.status_heartbeat_period, pace_s=pace)
        self._wall0 = time.perf_counter()
        self.error: Exception | None = None
        self._clock_pub = self.create_publisher(Clock, ROS.clock_topic, clock_qos())
        self._status_pub = self.create_publisher(SwarmStatus, ROS.status_topic, status_qos())
        viewer = GroundTruthMarkers(self, self.swarm.arena) if cfg.publish_ground_truth else None  # evaluation only
        gt_period = cfg.ground_truth_period
        self._ground_truth = GroundTruthPublisher(self, gt_period, viewer) if gt_period > 0 else None
        if self._ground_truth:
            self._ground_truth.after_step(self.swarm, None)
        freeze_use_sim_time(self)
        self.get_logger().info(
            f"{cfg.agents} biobots on {self.swarm.arena.name} (seed {cfg.seed}, tau_exit {cfg.tau_exit} s, dt "
            f"{cfg.dt} s) created in {self.biobot_creation_s:.2f} s; duration {self.duration} s, realtime_factor "
            f"{self.realtime_factor}, controller_hold {cfg.controller_hold}, max_lead {cfg.max_lead} s, "
            f"recorder_hold {cfg.recorder_hold}, min_tag_subscribers {cfg.min_tag_subscribers}")

    # ------------------------------------------------------------ the holds
    @property
    def done(self) -> bool:
        """True once ``duration`` is reached (or a step failed)."""
        return self.gate.done

    @property
    def duration(self) -> float:
        """Sim time the run stops at, s (a ``finished`` phase under ``controller_hold`` may shorten it)."""
        return self.gate.duration

    @property
    def t(self) -> float:
        """Sim time, s."""
        return self.swarm.t

    @property
    def steps(self) -> int:
        """Steps taken."""
        return self.world.steps

    def blocked(self) -> str | None:
        """Why the next step cannot be taken now (None if it can; :class:`EmulatorHolds`)."""
        reason = self.holds.blocked(self.swarm.t, self.swarm.params.dt, self.tags_published,
                                    lambda: min(b.tag_publisher.get_subscription_count() for b in self.biobots),
                                    self._status_pub.get_subscription_count)
        subs = self.holds.subscribers
        self.timing.update(matched=subs.matched_at, settled=subs.settled_at, first_phase=self.holds.first_phase_at)
        return reason

    # ----------------------------------------------------------------- step
    def publish_status(self) -> None:
        """Publish /clock and the SwarmStatus for the current sim time."""
        stamp = ns_to_time(seconds_to_ns(self.swarm.t))
        self._clock_pub.publish(Clock(clock=stamp))
        self._status_pub.publish(SwarmStatus(stamp=stamp, tags_published=self.tags_published,
                                             n_agents=self.swarm.n,
                                             hold_until=float(self.gate.hold_until(self.swarm.t))))

    def step_once(self) -> int:
        """Advance the world one step, publish its tags, the clock and the status; returns the step's tags."""
        first = self.steps == 0
        if first:
            self.timing["first_step_start"] = time.monotonic()
        pairs = self.world.step()
        t = self.swarm.t
        t_ns = seconds_to_ns(t)
        n = sum(self.biobots[i].publish_tags(t_ns, others) for i, others in tags_by_observer(pairs).items())
        self.tags_published += n
        self.publish_status()
        if self._ground_truth:
            self._ground_truth.after_step(self.swarm, pairs)
        self.gate.after_step(t)
        self.timing["last_step_end"] = time.monotonic()
        if first:
            self.timing["first_step_end"] = self.timing["last_step_end"]
        if first or self.done:
            self.write_timing()
        if t + TIME_TOL >= self._next_log:
            self.log_progress()
            while self._next_log <= t + TIME_TOL:
                self._next_log += self.log_period
        return n

    def log_progress(self) -> None:
        """Log the sim time, the tags so far and the pace (sim s per wall s)."""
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

    def publishers_to_flush(self) -> list:
        """The writers whose samples must be acknowledged before the process ends: status and every tag."""
        return [self._status_pub] + [b.tag_publisher for b in self.biobots]

    def start(self, executor) -> None:
        """Start stepping inside ``executor`` (call once; then spin the executor): each step is a task queued
        behind every waiting event, paced at ``realtime_factor`` if > 0 (:class:`~.step_chain.StepChain`)."""
        self._wall0 = time.perf_counter()
        self.publish_status()
        self._stepper.start(executor)

    def _fail(self, exc: Exception) -> None:
        """A step raised: kept for :meth:`run` to raise, and the world is finished."""
        self.error = exc
        self.gate.done = True

    def run(self, executor, *, wall_timeout: float | None = None, flush_timeout: float = ROS.emulator_flush_timeout,
            should_stop=None) -> bool:
        """Spin ``executor`` until ``duration`` (True), shutdown, ``should_stop()`` or ``wall_timeout`` s (False);
        then flush and wait for the recorder (:func:`~swarm_topo_ros.nodes.emulator_loop.run_emulator`)."""
        return run_emulator(self, executor, wall_timeout=wall_timeout, flush_timeout=flush_timeout,
                            should_stop=should_stop)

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
