"""Barcode estimates in a worker process, off the interpreter lock of the process that takes the tags.

Why (measured, ``bench/README.md`` "Estimates in a worker process"): scipy's
Dijkstra (the maxmin landmarks) holds the GIL; ripser mostly does.  Two
threads doing maxmin take 2.3 s where one takes 1.06 s, so an estimate in a
*thread* of the base station (0.4-0.9 s, twice with the confirming window)
stops its executor from taking tags for most of that time; the tag readers
fill, the emulator waits on ``max_lead``, and both cores idle half the run.
In a process of its own the estimate uses the other core while the node keeps
taking tags.

:class:`EstimatePool` is one spawned worker process (``spawn``: a fork of a
process that runs DDS threads is unsafe) that imports the pipeline as soon as
it is created (so the first barcode does not wait for the imports) and ignores
SIGINT (the owner's Ctrl-C shuts it down through :meth:`EstimatePool.close`);
if the owner dies the kernel kills it (``PR_SET_PDEATHSIG``: measured, a
worker blocked on its pipe outlived a SIGKILLed owner).  What comes back is
the estimate without the (n_l, n_w) landmark-to-witness distances of each
window (4.8 MB at 200 x 3000, needed for pictures, not for a Barcode).
No rclpy here.
"""
from __future__ import annotations

import dataclasses
import multiprocessing
import signal
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool

from swarm_topo_ros.defaults import TopologyParams
from swarm_topo_ros.events import Events
from swarm_topo_ros.parent_death import die_with_parent
from swarm_topo_ros.protocol.barcode_schedule import BarcodeJob, estimate_job
from swarm_topo_ros.topology.pipeline import TopologyEstimate

__all__ = ["EstimatePool", "EstimateWorkerDied", "slim_estimate"]


class EstimateWorkerDied(RuntimeError):
    """The worker process ended while (or before) computing an estimate; the message names its exit code."""


def slim_estimate(est: TopologyEstimate) -> TopologyEstimate:
    """``est`` (and its confirming window's estimate) without ``witness_distances``."""
    prev = None if est.previous is None else dataclasses.replace(est.previous, witness_distances=None)
    return dataclasses.replace(est, witness_distances=None, previous=prev)


def _worker_init() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    die_with_parent(signal.SIGKILL)  # a worker blocked on its pipe would outlive a killed owner


def _ready() -> bool:
    return True


def _estimate(events: Events, job: BarcodeJob, topology: TopologyParams, seed: int) -> TopologyEstimate:
    return slim_estimate(estimate_job(events, job, topology, seed))


class EstimatePool:
    """One worker process computing :func:`~swarm_topo_ros.protocol.barcode_schedule.estimate_job`.

    Calls come from one thread at a time (the base station's estimate thread);
    each blocks until its estimate is back, releasing the GIL meanwhile.
    """

    def __init__(self) -> None:
        self._pool: ProcessPoolExecutor | None = ProcessPoolExecutor(
            max_workers=1, mp_context=multiprocessing.get_context("spawn"), initializer=_worker_init)
        self._warm = self._pool.submit(_ready)  # start the process and its imports now

    def _process(self) -> multiprocessing.process.BaseProcess | None:
        procs = getattr(self._pool, "_processes", None) or {}  # ProcessPoolExecutor's {pid: Process}
        return next(iter(procs.values()), None)

    @property
    def pid(self) -> int | None:
        """The worker's process id (None before it started or after :meth:`close`)."""
        proc = self._process()
        return None if proc is None else proc.pid

    def estimate(self, events: Events, job: BarcodeJob, topology: TopologyParams, seed: int) -> TopologyEstimate:
        """The estimate of ``job`` over ``events``, computed in the worker (same result as in this process).

        Raises :class:`EstimateWorkerDied` (naming the pid and exit code) if the worker process is gone
        (killed, out of memory), and whatever the estimate itself raised.
        """
        if self._pool is None:
            raise EstimateWorkerDied("the estimate worker process was closed")
        proc = self._process()
        try:
            return self._pool.submit(_estimate, events, job, topology, seed).result()
        except BrokenProcessPool as exc:
            self.close()
            if proc is None:
                raise EstimateWorkerDied("the estimate worker process died") from exc
            proc.join(timeout=1.0)
            raise EstimateWorkerDied(f"the estimate worker process (pid {proc.pid}) died with exit code "
                                     f"{proc.exitcode}") from exc

    def close(self) -> None:
        """Stop the worker (an estimate in progress is abandoned); idempotent."""
        pool, self._pool = self._pool, None
        if pool is not None:
            pool.shutdown(wait=False, cancel_futures=True)
