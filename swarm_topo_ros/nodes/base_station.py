"""The base station node: encounter tags in, persistence barcodes out.

``BaseStationNode`` ("base_station", ``use_sim_time`` true unless overridden) subscribes to
``/encounter_tags`` (reliable, KEEP_ALL, volatile: ``qos.tag_subscription_qos``; with ``tag_shards`` K > 1
one reader on each of ``/encounter_tags/shard_0`` .. ``shard_{K-1}``), ``/swarm/status`` and
``/controller/phase`` and publishes ``/barcodes`` (reliable, transient local, depth 50).  It holds no science:

- each tag goes through the :class:`~swarm_topo_ros.protocol.tag_admission.TagFilter` (the topic is open to
  any writer on the domain; the rules and every refusal's reason are that module's); the two admitted tags
  of an encounter become one event ``(t, min, max)`` in the
  :class:`~swarm_topo_ros.topology.event_store.EventStore`;
- every ``barcode_period`` s of sim time, once the window ending at ``T`` is lossless (a status with stamp
  >= T matched by that many admitted tags), and at each phase end
  (:class:`~swarm_topo_ros.protocol.barcode_schedule.BarcodeScheduler`), it has the estimate computed and
  publishes a Barcode, in window order.

The estimate (0.1-0.9 s with its confirming window) is queued to a thread
(:mod:`~swarm_topo_ros.nodes.estimate_thread`) that hands it to a worker process
(``protocol/estimator.py``; ``estimate_workers``, default 1), so the executor keeps taking tags meanwhile.
If a worker process dies, an error names it and the estimates are computed in this process from then on.
Memory is bounded: events older than what any future window needs are dropped (``window = inf`` keeps
every event).

Parameters (read-only after start): see :mod:`swarm_topo_ros.nodes.base_station_params`.
"""
from __future__ import annotations

import math
import time

from rclpy.clock import Clock, ClockType
from rclpy.context import Context
from rclpy.node import Node
from rclpy.parameter import Parameter

from swarm_topo_msgs.msg import ControllerPhase, EncounterTag, SwarmStatus
from swarm_topo_ros.defaults import ROS
from swarm_topo_ros.nodes.barcode_output import BarcodeOutput
from swarm_topo_ros.nodes.base_station_params import declare_base_station_params
from swarm_topo_ros.nodes.convert import time_to_ns, time_to_seconds
from swarm_topo_ros.nodes.estimate_thread import EstimateThread
from swarm_topo_ros.nodes.params import freeze_use_sim_time
from swarm_topo_ros.nodes.qos import phase_qos, status_qos, tag_qos, tag_subscription_qos
from swarm_topo_ros.protocol.barcode_schedule import (
    WINDOW_SLACK,
    BarcodeJob,
    BarcodeScheduler,
    job_events_from,
)
from swarm_topo_ros.protocol.estimator import Estimator, make_estimator
from swarm_topo_ros.protocol.tag_admission import MALFORMED_REASONS, Admission, TagFilter
from swarm_topo_ros.protocol.tag_shards import tag_topics
from swarm_topo_ros.timebase import seconds_to_ns
from swarm_topo_ros.topology.event_store import EventStore


class BaseStationNode(Node):
    """Tags -> events -> barcodes.

    Args:
        context: rclpy context (default: the global one).
        parameter_overrides: list of ``rclpy.parameter.Parameter`` (see the module docstring).

    Attributes:
        store: the event store; admission: the tag filter; tracker: its lossless accounting.
        tags_received: every tag taken from DDS (valid or not).
        tags_dropped: malformed tags counted and dropped.
        tags_rejected: reason -> tags refused (malformed included); tags_admitted: tags in the map.
        output: the estimates as Barcode messages (``barcode_output.BarcodeOutput``); barcodes: its last
            ``ROS.barcodes_kept`` (100) published messages; estimator: what computes them now.
        n_agents: swarm size from the latest status (None before one).
    """

    def __init__(self, *, context: Context | None = None, parameter_overrides: list[Parameter] | None = None) -> None:
        super().__init__("base_station", context=context, parameter_overrides=parameter_overrides)
        if "use_sim_time" not in self._parameter_overrides:
            self.set_parameters([Parameter("use_sim_time", Parameter.Type.BOOL, True)])
        cfg = self.params = declare_base_station_params(self)
        self.topology, self.seed, self.barcode_period = cfg.topology, cfg.seed, cfg.barcode_period
        self.keep_all, self.compute_in_thread = cfg.tag_keep_all, cfg.compute_in_thread
        self._is_duplicate = None
        subscribed_ns = time.time_ns()
        self.store = EventStore()
        self.admission = TagFilter(lead_ns=seconds_to_ns(cfg.tag_lead), max_unclocked=ROS.tags_before_status_max,
                                   auth=cfg.tag_auth)
        self.tracker = self.admission.tracker
        self.tags_received = 0
        self._rejected_logged = dict(self.admission.rejected)
        self.n_agents: int | None = None
        self.schedule = BarcodeScheduler(self.barcode_period, self.topology, expect_phases=cfg.expect_controller)
        self._last_confirm_wall = time.monotonic()
        for topic in tag_topics(cfg.tag_shards):  # one reader per shard, one store (protocol/tag_shards.py)
            self.create_subscription(EncounterTag, topic, self.ingest_tag,
                                     tag_subscription_qos() if self.keep_all else tag_qos(cfg.tag_qos_depth))
        self.create_subscription(SwarmStatus, ROS.status_topic, self.ingest_status, status_qos())
        self.create_subscription(ControllerPhase, ROS.phase_topic, self.ingest_phase, phase_qos())
        self.create_timer(ROS.watchdog_period, self._watchdog, clock=Clock(clock_type=ClockType.STEADY_TIME))
        # the estimates in worker processes (``compute_in_process``), else in this process
        self.output = BarcodeOutput(self, make_estimator(
            cfg.estimate_workers if self.compute_in_thread and cfg.compute_in_process else 0), self.topology, self.seed)
        self.barcodes = self.output.barcodes
        self._thread = EstimateThread(self.output.compute, lambda job, exc: self.get_logger().error(
            f"barcode for {job[0]} failed: {exc!r}")) if self.compute_in_thread else None
        window = math.inf if self.topology.window is None else self.topology.window
        self.get_logger().info(f"window {window} s, barcode every {self.barcode_period} s, {self.topology}")
        if cfg.seed_bag:
            from swarm_topo_ros.bag import BagError
            from swarm_topo_ros.bag.preload import preload_base_station

            try:
                # tags both in the bag and still arriving live are taken once
                self._is_duplicate = preload_base_station(self, cfg.seed_bag, subscribed_ns=subscribed_ns)
            except BagError as exc:  # a start-up error in one line (node_main: exit 2), not a traceback
                self.destroy_node()
                raise ValueError(f"parameter seed_bag: {exc}") from None
        freeze_use_sim_time(self)

    @property
    def estimator(self) -> Estimator:
        """What computes the barcodes now (worker processes, or this process after a worker died)."""
        return self.output.estimator

    # ---------------------------------------------------------------- input
    @property
    def tags_dropped(self) -> int:
        """Malformed tags counted and dropped (invalid stamp, self encounter, unknown agent)."""
        return self.admission.malformed

    @property
    def tags_rejected(self) -> dict[str, int]:
        """reason -> tags refused so far (every reason of ``tag_admission.REASONS``)."""
        return dict(self.admission.rejected)

    @property
    def tags_admitted(self) -> int:
        """Tags admitted into the map (both tags of each corroborated encounter)."""
        return self.admission.admitted

    def ingest_tag(self, msg: EncounterTag) -> None:
        """One encounter tag (from DDS, a bag or a replay): filtered, counted, stored when corroborated."""
        if self._is_duplicate is not None and self._is_duplicate(msg):
            return
        self.tags_received += 1
        out = self.admission.add_tag(msg.stamp.sec, msg.stamp.nanosec, msg.observer, msg.observed, msg.mac.tobytes())
        if out.reason in MALFORMED_REASONS:
            self.get_logger().warning(
                f"dropped a malformed tag ({out.reason}): stamp {msg.stamp.sec} s {msg.stamp.nanosec} ns, "
                f"observer {msg.observer}, observed {msg.observed}", throttle_duration_sec=5.0)
        self._admit(out)

    def ingest_status(self, msg: SwarmStatus) -> None:
        """One /swarm/status: the sim clock and the lossless count; may confirm windows and queue barcodes."""
        self.n_agents = int(msg.n_agents)
        self._admit(self.admission.add_status(time_to_ns(msg.stamp), int(msg.tags_published), self.n_agents))

    def _admit(self, out: Admission) -> None:
        """Store the tags the filter admitted; queue the barcodes a newly confirmed time makes due."""
        for t_ns, i, j in out.tags:
            self.store.add_one(t_ns, i, j)  # the two tags of an encounter: one event
        if out.confirmed:
            self._schedule()

    def ingest_phase(self, msg: ControllerPhase) -> None:
        """One /controller/phase: opens, updates or closes a phase (a closed phase gets a phase-end barcode)."""
        self.schedule.on_phase(int(msg.index), msg.name, msg.motion, float(msg.t_start), float(msg.t_end),
                               bool(msg.finished), time_to_seconds(msg.header.stamp))
        self._schedule()

    # ------------------------------------------------------------- schedule
    def _schedule(self) -> None:
        """Queue every barcode whose window is now lossless, oldest first; then trim the store."""
        confirmed = self.tracker.confirmed
        if confirmed is None:
            return
        self._last_confirm_wall = time.monotonic()
        jobs = self.schedule.due(confirmed)
        for job in jobs:
            self._submit(job)
        if jobs:
            keep = self.schedule.keep_from(confirmed)
            if keep is not None:
                self.store.discard_before(keep)

    def _job_inputs(self, job: BarcodeJob) -> tuple:
        """What the estimate of ``job`` needs, taken now: its events, the tag counts, the run's agent groups
        as of its end, and whether tags no status accounts for (forged pairs) may lie in its windows."""
        events = self.store.events(job_events_from(job, self.topology), job.t_end)
        if job.t0 < self.store.horizon - WINDOW_SLACK:
            self.get_logger().warning(f"window [{job.t0:g}, {job.t_end:g}] s starts before the kept events "
                                      f"({self.store.horizon:g} s): computed on what is kept")
        counts = {"tags_received": self.tags_received, "tags_dropped": self.tags_dropped,
                  "tags_admitted": self.tags_admitted, "tags_excess": self.admission.excess,
                  "tags_rejected": self.tags_rejected}
        foreign = self.admission.tracker.excess_in(job_events_from(job, self.topology), job.t_end)
        return job, events, counts, self.store.agent_labels(job.t_end), foreign

    def _submit(self, job: BarcodeJob) -> None:
        if self._thread is not None:
            self._thread.put(self._job_inputs(job))
        else:
            self.output.compute(*self._job_inputs(job))

    def compute_now(self, job: BarcodeJob) -> None:
        """Compute and publish the barcode of ``job`` from the events held now, in the calling thread
        (tests and tools; the node itself queues its jobs to the estimate thread)."""
        self.output.compute(*self._job_inputs(job))

    # -------------------------------------------------------------- compute
    def wait_idle(self, timeout: float = 10.0) -> bool:
        """Block until every queued barcode has been computed (for tests and clean shutdown)."""
        return self._thread is None or self._thread.wait_idle(timeout)

    def _watchdog(self) -> None:
        report = self.admission.refusals_since(self._rejected_logged)
        if report is not None:
            self._rejected_logged = dict(self.admission.rejected)
            self.get_logger().warning(report)
        confirmed = self.tracker.confirmed
        if self.schedule.waiting_for_first_phase and confirmed is not None and confirmed >= self.schedule.next_periodic:
            self.get_logger().warning(f"sim time {confirmed:g} s is confirmed but no /controller/phase message has "
                                      "come (expect_controller): the periodic barcodes wait for the controller's "
                                      "first phase", throttle_duration_sec=ROS.watchdog_period)
        if self.tracker.missing and time.monotonic() - self._last_confirm_wall > ROS.watchdog_period:
            self.get_logger().warning(self.tracker.stall_report() + " Reliable repair re-sends tags this reader "
                                      "did not take, which with hundreds of biobots can take minutes; tags sent "
                                      "before this reader matched their writer never come (the tag topic is "
                                      "volatile) (docs/ros_graph.md, 'Swarm size').")

    def destroy_node(self) -> None:
        """Stop the worker (queued barcodes are abandoned; the one being computed finishes) and destroy."""
        if self._thread is not None:
            self._thread.stop()
            self._thread = None
        self.output.close()
        super().destroy_node()


def main(args=None) -> int:
    """``base_station`` console script: spin until SIGINT/SIGTERM."""
    import rclpy

    from swarm_topo_ros.fastdds_profile import ensure_profile
    from swarm_topo_ros.nodes.node_main import node_main

    ensure_profile()  # readers hold ROS.tag_qos_depth unread samples, not Fast DDS's 5000

    def spin(node, executor, stop) -> int:
        while not stop() and rclpy.ok(context=node.context):
            executor.spin_once(timeout_sec=0.5)
        return 0

    return node_main("base_station", BaseStationNode, spin, args)


if __name__ == "__main__":
    raise SystemExit(main())
