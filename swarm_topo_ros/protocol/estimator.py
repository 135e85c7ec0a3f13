"""One way to have a barcode estimated: in this process, or in a pool of worker processes (pure, no rclpy).

Every caller asks an :class:`Estimator` for the estimate of a
:class:`~swarm_topo_ros.protocol.barcode_schedule.BarcodeJob` over the events
it holds and the run's agent groups as of the job's window end
(:meth:`~swarm_topo_ros.topology.event_store.EventStore.agent_labels`): the
base station (which chooses one at start-up and falls back to
:class:`InProcessEstimator` if its workers die), the closed loop and
``swarm-topo analyze``.  Both give the same estimate for the same inputs.
"""
from __future__ import annotations

from typing import Protocol

import numpy as np

from swarm_topo_ros.defaults import TopologyParams
from swarm_topo_ros.events import Events
from swarm_topo_ros.protocol.barcode_schedule import BarcodeJob, estimate_job
from swarm_topo_ros.topology.estimate_record import TopologyEstimate
from swarm_topo_ros.topology.kernels import warm_up

__all__ = ["Estimator", "InProcessEstimator", "make_estimator"]


class Estimator(Protocol):
    """What computes a job's barcode."""

    def estimate(self, events: Events, job: BarcodeJob, topology: TopologyParams, seed: int,
                 agent_labels: np.ndarray | None = None) -> TopologyEstimate: ...

    def close(self) -> None: ...


class InProcessEstimator:
    """The estimate in the calling thread (:func:`~swarm_topo_ros.protocol.barcode_schedule.estimate_job`).
    Creating it loads the compiled kernels (:func:`~swarm_topo_ros.topology.kernels.warm_up`: about 0.3 s once
    per process, nothing after), so that the first barcode does not pay it."""

    def __init__(self) -> None:
        warm_up()

    def estimate(self, events: Events, job: BarcodeJob, topology: TopologyParams, seed: int,
                 agent_labels: np.ndarray | None = None) -> TopologyEstimate:
        return estimate_job(events, job, topology, seed, agent_labels)

    def close(self) -> None:
        """Nothing to release."""


def make_estimator(workers: int) -> Estimator:
    """``workers`` worker processes (:class:`~swarm_topo_ros.protocol.estimate_pool.EstimatePool`), or this
    process with 0."""
    if workers <= 0:
        return InProcessEstimator()
    from swarm_topo_ros.protocol.estimate_pool import EstimatePool

    return EstimatePool(workers)
