"""The base station node: encounter tags in, persistence barcodes out.

``BaseStationNode`` ("base_station", ``use_sim_time`` true unless overridden)
subscribes to ``/encounter_tags`` (reliable, KEEP_ALL, volatile: ``qos.tag_subscription_qos``),
``/swarm/status`` and ``/controller/phase`` and publishes ``/barcodes``
(reliable, transient local, depth 50).  It holds no science:

- each tag goes through a :class:`~swarm_topo_ros.protocol.tag_admission.TagFilter`
  (the topic is open to any writer on the domain): an encounter enters the
  map only when both biobots of the pair reported it with one stamp; ids must
  be < the swarm size of the status, stamps after what is confirmed and not
  ahead of the newest status by more than ``tag_lead``; a one-sided tag is
  held until its partner comes or its window is confirmed lossless.  Every
  refused tag is counted by reason (``tags_rejected``, and in each Barcode);
  malformed ones (invalid stamp, self encounter, unknown agent) also in
  ``tags_dropped``;
- the two admitted tags of an encounter become one event ``(t, min, max)`` in
  an :class:`~swarm_topo_ros.topology.event_store.EventStore` and are counted
  by the filter's :class:`~swarm_topo_ros.protocol.lossless_tracker.LosslessTracker`
  (admitted tags only: foreign ones cannot make a window look complete);
- every ``barcode_period`` s of sim time, for the window ending at
  ``T = k * barcode_period``, once a status with stamp >= T has been matched by
  that many admitted tags (the contract's lossless condition), it runs
  :func:`~swarm_topo_ros.topology.pipeline.estimate` and publishes a Barcode;
- when a controller phase ends (the next phase message, or ``finished``,
  arrives) it publishes a ``phase_end`` barcode over
  ``[max(t_start, t_end - window), t_end]`` once that is lossless.

The estimate (0.2-0.9 s with its confirming window) is handed by a worker
thread to a worker process (:class:`~swarm_topo_ros.protocol.estimate_pool.EstimatePool`;
``estimate_workers``, default 1; 2 computes the window and its confirming window at once),
so the executor keeps taking tags from DDS meanwhile: in a thread the
estimate holds the GIL and the reader history fills (``bench/README.md``);
barcodes are published in window order.  If a worker process dies, an
error names it and the thread computes the estimates from then on.

Memory is bounded: events older than what any future window needs are
dropped (with ``window = inf`` every event is kept).  An open-ended phase
(``t_end = inf``) keeps at most two windows back from the confirmed time.

Parameters (read-only after start): see :mod:`swarm_topo_ros.nodes.base_station_params`.
"""
from __future__ import annotations

import math
import queue
import threading
import time
from collections import deque

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter

from swarm_topo_msgs.msg import Barcode, ControllerPhase, EncounterTag, SwarmStatus
from swarm_topo_ros.defaults import ROS
from swarm_topo_ros.nodes.base_station_params import declare_base_station_params
from swarm_topo_ros.nodes.convert import estimate_to_barcode, time_to_ns, time_to_seconds
from swarm_topo_ros.nodes.params import freeze_use_sim_time, publish_unless_shut_down
from swarm_topo_ros.nodes.qos import barcode_qos, phase_qos, status_qos, tag_qos, tag_subscription_qos
from swarm_topo_ros.protocol.barcode_schedule import (
    WINDOW_SLACK,
    BarcodeJob,
    BarcodeScheduler,
    job_events_from,
    unaccounted,
)
from swarm_topo_ros.protocol.estimate_pool import EstimateWorkerDied
from swarm_topo_ros.protocol.estimator import Estimator, InProcessEstimator, make_estimator
from swarm_topo_ros.protocol.tag_admission import MALFORMED_REASONS, Admission, TagFilter
from swarm_topo_ros.timebase import ns_to_seconds, seconds_to_ns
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
        barcodes: the last ``ROS.barcodes_kept`` (100) published Barcode messages.
        n_agents: swarm size from the latest status (None before one).
    """

    def __init__(self, *, context=None, parameter_overrides=None) -> None:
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
        self.barcodes: deque[Barcode] = deque(maxlen=ROS.barcodes_kept)
        self.schedule = BarcodeScheduler(self.barcode_period, self.topology)
        self._last_confirm_wall = time.monotonic()
        self._barcode_pub = self.create_publisher(Barcode, ROS.barcode_topic, barcode_qos())
        self.create_subscription(EncounterTag, ROS.tag_topic, self.ingest_tag,
                                 tag_subscription_qos() if self.keep_all else tag_qos(cfg.tag_qos_depth))
        self.create_subscription(SwarmStatus, ROS.status_topic, self.ingest_status, status_qos())
        self.create_subscription(ControllerPhase, ROS.phase_topic, self.ingest_phase, phase_qos())
        self.create_timer(ROS.watchdog_period, self._watchdog, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self._jobs: queue.Queue = queue.Queue()
        self._worker = None
        #: what computes the barcodes: worker processes (``compute_in_process``), else this process
        self.estimator: Estimator = make_estimator(
            cfg.estimate_workers if self.compute_in_thread and cfg.compute_in_process else 0)
        if self.compute_in_thread:
            self._worker = threading.Thread(target=self._work, name="base_station_estimate", daemon=True)
            self._worker.start()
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
        if self._worker is not None:
            self._jobs.put(self._job_inputs(job))
        else:
            self._compute(*self._job_inputs(job))

    def compute_now(self, job: BarcodeJob) -> None:
        """Compute and publish the barcode of ``job`` from the events held now, in the calling thread
        (tests and tools; the node itself queues its jobs to the estimate thread)."""
        self._compute(*self._job_inputs(job))

    # -------------------------------------------------------------- compute
    def _work(self) -> None:
        while True:
            item = self._jobs.get()
            try:
                if item is None:
                    return
                self._compute(*item)
            except Exception as exc:  # a failed estimate must not kill the worker
                self.get_logger().error(f"barcode for {item[0]} failed: {exc!r}")
            finally:
                self._jobs.task_done()

    def _compute(self, job: BarcodeJob, events, counts: dict, labels=None, foreign: bool = False) -> None:
        tic = time.perf_counter()
        est = self._estimate(job, events, labels)
        if foreign:
            est = unaccounted(est)
        msg = estimate_to_barcode(est, phase=job.phase, motion=job.motion, phase_end=job.phase_end, **counts)
        if not publish_unless_shut_down(self, self._barcode_pub, msg):
            return  # shutting down: the barcode (and its log line) would go to a closed context
        self.barcodes.append(msg)
        kind = f"phase {job.phase} end" if job.phase_end else "periodic"
        self.get_logger().info(
            f"barcode ({kind}) window [{est.window[0]:.1f}, {est.window[1]:.1f}] s: betti {tuple(est.betti)}, "
            f"{est.n_events_window} events, computed in {time.perf_counter() - tic:.2f} s")

    def _estimate(self, job: BarcodeJob, events, labels=None):
        try:
            return self.estimator.estimate(events, job, self.topology, self.seed, labels)
        except EstimateWorkerDied as exc:
            self.get_logger().error(f"{exc}; the estimates are computed in this process from now on")
            self.estimator = InProcessEstimator()
        return self.estimator.estimate(events, job, self.topology, self.seed, labels)

    def wait_idle(self, timeout: float = 10.0) -> bool:
        """Block until every queued barcode has been computed (for tests and clean shutdown)."""
        end = time.monotonic() + timeout
        while self._worker is not None and time.monotonic() < end:
            if self._jobs.unfinished_tasks == 0:
                return True
            time.sleep(0.01)
        return self._worker is None or self._jobs.unfinished_tasks == 0

    def _watchdog(self) -> None:
        rejected = self.admission.rejected
        new = {r: c - self._rejected_logged[r] for r, c in rejected.items() if c != self._rejected_logged[r]}
        if new:
            self._rejected_logged = dict(rejected)
            self.get_logger().warning(
                "refused tags since the last report: " + ", ".join(f"{r} {n}" for r, n in new.items())
                + f" (admitted {self.admission.admitted}, held {self.admission.held}"
                + (f", EXCESS {self.admission.excess} over tags_published" if self.admission.excess else "") + ")")
        missing = self.tracker.missing
        if missing and time.monotonic() - self._last_confirm_wall > ROS.watchdog_period:
            st = self.tracker.last_status
            self.get_logger().warning(
                f"{missing} tags missing up to sim t = {self.tracker.pending_since:g} s "
                f"(latest status {ns_to_seconds(st[0]) if st else float('nan'):g} s); no barcode until they "
                "arrive. Reliable repair re-sends tags this reader did not take, which with hundreds of "
                "biobots can take minutes; tags sent before this reader matched their writer never come (the "
                "tag topic is volatile) (docs/ros_graph.md, 'Swarm size').")

    def destroy_node(self) -> None:
        """Stop the worker (queued barcodes are abandoned; the one being computed finishes) and destroy."""
        if self._worker is not None:
            while True:
                try:
                    self._jobs.get_nowait()
                    self._jobs.task_done()
                except queue.Empty:
                    break
            self._jobs.put(None)
            self._worker.join(timeout=10.0)
            self._worker = None
        self.estimator.close()
        self.estimator = InProcessEstimator()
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
