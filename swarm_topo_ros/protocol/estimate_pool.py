"""Barcode estimates in worker processes, off the interpreter lock of the process that takes the tags.

Why (measured before the compiled kernels of ``topology/kernels.py``, which
release the GIL, ``bench/README.md`` "No local matching, estimates in a worker
process"): scipy's Dijkstra (the maxmin landmarks) held the GIL; ripser
mostly does.  Two threads doing maxmin take 2.3 s where one takes 1.06 s, so
an estimate in a *thread* of the base station (0.4-0.9 s with the confirming
window) stops its executor from taking tags for most of that time; the tag
readers fill and the emulator waits on ``max_lead``.  In a process of its own
the estimate uses the other core while the node keeps taking tags.

:class:`EstimatePool` is spawned worker processes (``spawn``: a fork of a
process that runs DDS threads is unsafe; with two, a window and its
confirming window, independent, are computed at once) that import the
pipeline as soon as they are created (so the first barcode does not wait for
the imports) and ignore SIGINT (the owner's Ctrl-C shuts them down through
:meth:`EstimatePool.close`); if the owner dies the kernel kills them
(``PR_SET_PDEATHSIG``: measured, a worker blocked on its pipe outlived a
SIGKILLed owner).  What comes back is each window's estimate without its
(n_l, n_w) landmark-to-witness distances (4.8 MB at 200 x 3000, needed for
pictures, not for a Barcode).
No rclpy here.
"""
from __future__ import annotations

import dataclasses
import multiprocessing
import signal
import time
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool

import numpy as np

from swarm_topo_ros.defaults import ROS, TopologyParams
from swarm_topo_ros.events import Events
from swarm_topo_ros.parent_death import die_with_parent
from swarm_topo_ros.protocol.barcode_schedule import BarcodeJob, job_plan
from swarm_topo_ros.topology.estimate_record import TopologyEstimate
from swarm_topo_ros.topology.kernels import warm_up
from swarm_topo_ros.topology.pipeline import EstimatePlan, combine_estimate, estimate_window

__all__ = ["EstimatePool", "EstimateWorkerDied", "slim_estimate"]

_REAP_TIMEOUT_S = 2.0  # wall s to wait for each terminated worker in close()


class EstimateWorkerDied(RuntimeError):
    """A worker process ended while (or before) computing an estimate; the message names its pid and exit code."""


def slim_estimate(est: TopologyEstimate) -> TopologyEstimate:
    """``est`` (and its confirming window's estimate) without ``witness_distances``."""
    prev = None if est.previous is None else dataclasses.replace(est.previous, witness_distances=None)
    return dataclasses.replace(est, witness_distances=None, previous=prev)


def _worker_init() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    die_with_parent(signal.SIGKILL)  # a worker blocked on its pipe would outlive a killed owner


def _ready() -> bool:
    warm_up()  # numba's first call, at start-up rather than in the first barcode
    return True


def _window(events: Events, params: TopologyParams, plan: EstimatePlan, previous: bool) -> TopologyEstimate:
    return slim_estimate(estimate_window(events, params, plan, previous))


class EstimatePool:
    """Worker processes computing :func:`~swarm_topo_ros.protocol.barcode_schedule.estimate_job`.

    Args:
        workers: processes (default ``ROS.estimate_workers``, 1).  The window and its confirming window
            are independent (:func:`~swarm_topo_ros.topology.pipeline.plan_estimate`): with 2 they are
            computed at once, a barcode taking about one window's time when two cores are free; 1 computes
            them in turn.

    Calls come from one thread at a time (the base station's estimate thread);
    each blocks until its estimate is back, releasing the GIL meanwhile.
    """

    def __init__(self, workers: int = ROS.estimate_workers) -> None:
        if workers < 1:
            raise ValueError(f"workers must be >= 1, got {workers}")
        self._pool: ProcessPoolExecutor | None = ProcessPoolExecutor(
            max_workers=int(workers), mp_context=multiprocessing.get_context("spawn"), initializer=_worker_init)
        # start the processes and their imports now
        self._warm = [self._pool.submit(_ready) for _ in range(int(workers))]

    def wait_ready(self, timeout: float | None = None) -> None:
        """Block until every worker has started and done its imports (``timeout`` s each; None: no limit)."""
        for w in self._warm:
            w.result(timeout)

    def _processes(self) -> list[multiprocessing.process.BaseProcess]:
        procs = getattr(self._pool, "_processes", None) or {}  # ProcessPoolExecutor's {pid: Process}
        return list(procs.values())

    @property
    def pids(self) -> list[int]:
        """The workers' process ids (empty before they started or after :meth:`close`)."""
        return [p.pid for p in self._processes() if p.pid is not None]

    def estimate(self, events: Events, job: BarcodeJob, topology: TopologyParams, seed: int,
                 agent_labels: np.ndarray | None = None) -> TopologyEstimate:
        """The estimate of ``job`` over ``events``, computed in the worker (same result as in this process).

        Raises :class:`EstimateWorkerDied` (naming the pid and exit code) if the worker process is gone
        (killed, out of memory), and whatever the estimate itself raised.
        """
        if self._pool is None:
            raise EstimateWorkerDied("the estimate worker process was closed")
        procs = self._processes()
        params, plan = job_plan(events, job, topology, seed, agent_labels)
        try:
            futures = [self._pool.submit(_window, events, params, plan, False)]
            if plan.previous is not None:
                futures.append(self._pool.submit(_window, events, params, plan, True))
            results = [f.result() for f in futures]
        except BrokenProcessPool as exc:
            self.close()
            # the executor's own thread reaps the workers too: wait until it has recorded their exit codes
            deadline = time.monotonic() + _REAP_TIMEOUT_S
            while any(p.exitcode is None for p in procs) and time.monotonic() < deadline:
                for p in procs:
                    p.join(timeout=0.05)
            ended = [p for p in procs if p.exitcode is not None]
            # the executor terminates the other workers (SIGTERM) once one is gone: name the one that died first
            culprits = [p for p in ended if p.exitcode != -signal.SIGTERM] or ended
            dead = ", ".join(f"pid {p.pid} exit code {p.exitcode}" for p in culprits) or "unknown"
            raise EstimateWorkerDied(f"an estimate worker process died ({dead})") from exc
        return combine_estimate(plan, results[0], results[1] if len(results) > 1 else None)

    def close(self) -> None:
        """Stop the workers (an estimate in progress is abandoned); idempotent."""
        procs = self._processes()
        pool, self._pool = self._pool, None
        if pool is None:
            return
        pool.shutdown(wait=False, cancel_futures=True)
        # end the workers now and reap them, then the executor's thread: an owner that exits right after
        # (a start-up error) must not leave that thread running into interpreter shutdown (CPython #83386)
        for p in procs:
            if p.exitcode is None:
                p.terminate()
        for p in procs:
            p.join(timeout=_REAP_TIMEOUT_S)
        pool.shutdown(wait=True)
