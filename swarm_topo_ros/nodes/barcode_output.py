"""The base station's output: one barcode job's estimate, as a Barcode message on ``/barcodes``.

:class:`BarcodeOutput` computes a job's estimate with the station's
:class:`~swarm_topo_ros.protocol.estimator.Estimator` (if its worker process
dies, an error names it and the estimates are computed in this process from
then on), marks it undetermined when tags no status accounts for lie in its
windows (:func:`~swarm_topo_ros.protocol.barcode_schedule.unaccounted`),
publishes it with the station's tag counts, keeps the last
``ROS.barcodes_kept`` messages, and logs one line.  It runs in the estimate
thread (or the caller's); a barcode is not published into a context that is
shutting down.
"""
from __future__ import annotations

import time
from collections import deque

from rclpy.node import Node

from swarm_topo_msgs.msg import Barcode
from swarm_topo_ros.defaults import ROS, TopologyParams
from swarm_topo_ros.nodes.convert import estimate_to_barcode
from swarm_topo_ros.nodes.params import publish_unless_shut_down
from swarm_topo_ros.nodes.qos import barcode_qos
from swarm_topo_ros.protocol.barcode_schedule import BarcodeJob, same_estimate, unaccounted
from swarm_topo_ros.protocol.estimate_pool import EstimateWorkerDied
from swarm_topo_ros.protocol.estimator import Estimator, InProcessEstimator
from swarm_topo_ros.topology.estimate_record import TopologyEstimate

__all__ = ["BarcodeOutput"]


class BarcodeOutput:
    """Jobs in, Barcode messages out (see the module docstring).

    Args:
        node: the base station (its publisher, logger, context).
        estimator: what computes the estimates.
        topology: the estimate's parameters; seed: its seed.

    Attributes:
        estimator: what computes them now (an in-process one after a worker died).
        barcodes: the last ``ROS.barcodes_kept`` published Barcode messages.
    """

    def __init__(self, node: Node, estimator: Estimator, topology: TopologyParams, seed: int) -> None:
        self.node, self.estimator, self.topology, self.seed = node, estimator, topology, seed
        self.barcodes: deque[Barcode] = deque(maxlen=ROS.barcodes_kept)
        self._pub = node.create_publisher(Barcode, ROS.barcode_topic, barcode_qos())
        self._last: tuple[BarcodeJob, TopologyEstimate] | None = None  # the job before and its estimate

    def compute(self, job: BarcodeJob, events, counts: dict, labels=None, foreign: bool = False) -> None:
        """Estimate ``job`` on ``events`` (with the run's agent ``labels``), publish it with ``counts``
        (the station's tag counts); ``foreign``: forged tags may lie in its windows."""
        tic = time.perf_counter()
        est = self._estimate(job, events, labels)
        if foreign:
            est = unaccounted(est)
        msg = estimate_to_barcode(est, phase=job.phase, motion=job.motion, phase_end=job.phase_end, **counts)
        if not publish_unless_shut_down(self.node, self._pub, msg):
            return  # shutting down: the barcode (and its log line) would go to a closed context
        self.barcodes.append(msg)
        kind = f"phase {job.phase} end" if job.phase_end else "periodic"
        self.node.get_logger().info(
            f"barcode ({kind}) window [{est.window[0]:.1f}, {est.window[1]:.1f}] s: betti {tuple(est.betti)}, "
            f"{est.n_events_window} events, computed in {time.perf_counter() - tic:.2f} s")

    def _estimate(self, job: BarcodeJob, events, labels=None) -> TopologyEstimate:
        """The estimate of ``job``; the one of the job before when it has the same window (a phase-end barcode
        at a periodic barcode's time: :func:`~swarm_topo_ros.protocol.barcode_schedule.same_estimate`)."""
        if self._last is not None and same_estimate(self._last[0], job):
            return self._last[1]
        try:
            est = self.estimator.estimate(events, job, self.topology, self.seed, labels)
        except EstimateWorkerDied as exc:
            self.node.get_logger().error(f"{exc}; the estimates are computed in this process from now on")
            self.estimator = InProcessEstimator()
            est = self.estimator.estimate(events, job, self.topology, self.seed, labels)
        self._last = (job, est)
        return est

    def close(self) -> None:
        """Stop the estimator's workers (an in-process estimator from then on)."""
        self.estimator.close()
        self.estimator = InProcessEstimator()
