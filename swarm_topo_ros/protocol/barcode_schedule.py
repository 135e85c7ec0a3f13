"""Which barcodes are due, over which windows, once sim time is confirmed lossless (pure).

The base station publishes two kinds of barcode (``docs/ros_graph.md``):

- **periodic**, at every ``T = k * period`` s of sim time, over the longest
  window ``[t0, T]`` that neither exceeds ``window`` nor reaches back into an
  earlier phase (whose motion model differs);
- **phase end**, when a controller phase closes at ``end``, over
  ``[max(t_start, end - window), end]``.

A barcode is computed only once every tag up to its window's end has arrived
(``confirmed``, from the lossless accounting), and a periodic one only once
the phase its ``T`` belongs to is known.  :class:`BarcodeScheduler` holds
that rule; the base station, the closed loop (``protocol/closed_loop.py``) and
``swarm-topo analyze`` use it, and :func:`job_params` / :func:`job_events_from`
say what an estimate of a job reads.  Times are sim time, s.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from swarm_topo_ros.defaults import TopologyParams
from swarm_topo_ros.events import Events
from swarm_topo_ros.protocol.phase_log import LoggedPhase, PhaseLog
from swarm_topo_ros.timebase import MATCH_TOL, TIME_TOL
from swarm_topo_ros.topology.pipeline import (
    EstimatePlan,
    TopologyEstimate,
    estimate_planned,
    events_needed_from,
    plan_estimate,
)
from swarm_topo_ros.topology.significance import REASON_UNACCOUNTED, UNDETERMINED

__all__ = ["WINDOW_SLACK", "BarcodeJob", "BarcodeScheduler", "estimate_job", "job_events_from", "job_params",
           "same_estimate", "unaccounted",
           "periodic_window_start", "phase_start_at"]

#: Events this much older than a window's start are read anyway (float slack on event times), s.
WINDOW_SLACK = MATCH_TOL


@dataclass(frozen=True)
class BarcodeJob:
    """One barcode to compute: window ``[t0, t_end]`` (s) inside the phase that starts at ``t_min`` (s).

    ``phase``/``motion`` name the phase (empty before any phase message);
    ``phase_end``: the phase-end barcode (else periodic).
    """

    t_end: float
    t0: float
    phase: str
    motion: str
    phase_end: bool
    t_min: float = 0.0


def same_estimate(a: BarcodeJob, b: BarcodeJob, tol: float = TIME_TOL) -> bool:
    """Whether jobs ``a`` and ``b`` have one estimate: the same window, phase start and motion, whether
    periodic or phase end (a phase that ends on a periodic barcode's time gets both, with one window).
    Their estimates read the same events and the run's agent groups as of the same time."""
    return (a.motion == b.motion and abs(a.t_end - b.t_end) <= tol and abs(a.t_min - b.t_min) <= tol
            and (a.t0 == b.t0 or abs(a.t0 - b.t0) <= tol))


def phase_start_at(t_end: float, phase_starts: list[float], tol: float = TIME_TOL) -> float:
    """Start (s) of the phase a barcode at ``t_end`` belongs to (0 before any phase).

    ``phase_starts`` are the start times of the phases seen so far, in order;
    the barcode at a phase boundary belongs to the phase that ends there.
    No window (nor the confirming window before it) reaches back past it.
    """
    start = 0.0
    for k, s in enumerate(phase_starts):
        if s < t_end - tol or (k == 0 and s <= t_end + tol):
            start = s
    return start


def periodic_window_start(t_end: float, window: float | None, phase_starts: list[float],
                          tol: float = TIME_TOL) -> float:
    """Start (s) of the longest window of a periodic barcode at ``t_end``: it never reaches back
    into an earlier phase (:func:`phase_start_at`) nor before t = 0.
    """
    start = phase_start_at(t_end, phase_starts, tol)
    return start if window is None else max(start, t_end - window)


def job_params(job: BarcodeJob, topology: TopologyParams) -> TopologyParams:
    """The estimate's parameters for ``job``: ``topology`` with the job's window length."""
    return topology if math.isinf(job.t0) else replace(topology, window=job.t_end - job.t0)


def job_events_from(job: BarcodeJob, topology: TopologyParams) -> float:
    """Earliest event time (s) the estimate of ``job`` reads (the confirming window included, minus slack)."""
    return events_needed_from(job.t0, job.t_end, job.t_min, topology) - WINDOW_SLACK


def job_plan(events: Events, job: BarcodeJob, topology: TopologyParams, seed: int,
             agent_labels: np.ndarray | None = None) -> tuple[TopologyParams, EstimatePlan]:
    """The estimate's parameters for ``job`` and the windows it computes
    (:func:`~swarm_topo_ros.topology.pipeline.plan_estimate`; ``agent_labels``: the run's agent groups)."""
    params = job_params(job, topology)
    return params, plan_estimate(events, params, t_end=job.t_end, seed=seed, t_min=job.t_min,
                                 motion=job.motion or None, agent_labels=agent_labels)


def estimate_job(events: Events, job: BarcodeJob, topology: TopologyParams, seed: int,
                 agent_labels: np.ndarray | None = None) -> TopologyEstimate:
    """The barcode of ``job``: :func:`~swarm_topo_ros.topology.pipeline.estimate` over its window.

    ``events``: at least the events in ``[job_events_from(job), job.t_end]`` (more are ignored);
    ``agent_labels``: the groups of every encounter so far (:meth:`EventStore.agent_labels`).
    """
    params, plan = job_plan(events, job, topology, seed, agent_labels)
    return estimate_planned(events, params, plan)


def unaccounted(est: TopologyEstimate) -> TopologyEstimate:
    """``est`` undetermined because its windows hold tags no ``/swarm/status`` accounts for (forged
    two-sided pairs: :attr:`~swarm_topo_ros.protocol.lossless_tracker.LosslessTracker.excess_spans`)."""
    if REASON_UNACCOUNTED in est.reasons:
        return est
    return replace(est, verdict=UNDETERMINED, confidence=min(est.confidence, 0.49),
                   reasons=[*est.reasons, REASON_UNACCOUNTED])


class BarcodeScheduler:
    """Periodic and phase-end barcode jobs, released in window order as sim time is confirmed.

    Args:
        period: sim-time period of the periodic barcodes, s (> 0).
        topology: the estimate's parameters (its ``window``, s or None = every event, and
            ``confirm_previous_window`` set how far back events are needed).
        expect_phases: a controller will publish phases: no periodic job is released before the first
            phase message (else a barcode confirmed before that message arrived would have no phase; the
            base station with a launched controller, ``expect_controller``).

    Attributes:
        phases: the :class:`PhaseLog` of the phase messages taken.
        next_periodic: sim time (s) of the next periodic barcode.
    """

    def __init__(self, period: float, topology: TopologyParams, expect_phases: bool = False) -> None:
        if not period > 0:
            raise ValueError(f"barcode period must be > 0 s, got {period}")
        self.period = float(period)
        self.topology = topology
        self.expect_phases = bool(expect_phases)
        self.phases = PhaseLog()
        self.next_periodic = self.period
        self._phase_jobs: list[BarcodeJob] = []

    # ------------------------------------------------------------------ input
    def on_phase(self, index: int, name: str, motion: str, t_start: float, t_end: float, finished: bool,
                 stamp: float) -> BarcodeJob | None:
        """Take one controller phase message (see :class:`PhaseLog`); a phase it closes gets a phase-end
        job (returned, and released by :meth:`due` once its end is confirmed)."""
        closed = self.phases.update(index, name, motion, t_start, t_end, finished, stamp)
        if closed is None:
            return None
        job = self.phase_end_job(closed)
        self._phase_jobs.append(job)
        self._phase_jobs.sort(key=lambda j: j.t_end)
        return job

    # -------------------------------------------------------------------- jobs
    def phase_end_job(self, ph: LoggedPhase) -> BarcodeJob:
        """The phase-end barcode of a closed phase: ``[max(t_start, end - window), end]``."""
        if ph.end is None:
            raise ValueError(f"phase {ph.name!r} is not closed")
        w = self.topology.window
        t0 = ph.t_start if w is None else max(ph.t_start, ph.end - w)
        return BarcodeJob(ph.end, t0, ph.name, ph.motion, True, ph.t_start)

    def periodic_job(self, t: float) -> BarcodeJob:
        """The periodic barcode at sim time ``t`` (s) with the phases known now."""
        ph = self.phases.phase_at(t)
        starts = self.phases.starts
        return BarcodeJob(t, periodic_window_start(t, self.topology.window, starts), ph.name if ph else "",
                          ph.motion if ph else "", False, phase_start_at(t, starts))

    @property
    def waiting_for_first_phase(self) -> bool:
        """``expect_phases`` and no phase message taken yet: no periodic job is released."""
        return self.expect_phases and self.phases.current is None

    def due(self, confirmed: float | None) -> list[BarcodeJob]:
        """Every job whose window is lossless now that sim time ``confirmed`` (s) is: periodic ones up to
        ``confirmed`` (stopping where the phase of ``T`` is not known yet, or, with ``expect_phases``,
        before the first phase message), then phase-end ones, sorted by window end (a periodic job before
        the phase-end job of the same instant)."""
        if confirmed is None:
            return []
        jobs = []
        while self.next_periodic <= confirmed + TIME_TOL:
            t = self.next_periodic
            if self.phases.waiting_for_phase(t) or self.waiting_for_first_phase:
                break  # the phase T belongs to is not known yet: wait for its phase message (deterministic)
            jobs.append(self.periodic_job(t))
            self.next_periodic = round(self.next_periodic + self.period, 9)
        while self._phase_jobs and self._phase_jobs[0].t_end <= confirmed + TIME_TOL:
            jobs.append(self._phase_jobs.pop(0))
        jobs.sort(key=lambda j: (j.t_end, j.phase_end))
        return jobs

    def keep_from(self, confirmed: float | None) -> float | None:
        """Earliest event time (s) any future job may read (None: keep every event, ``window`` None).

        Covers the next periodic windows (with the confirming window before them), the pending phase-end
        jobs, and the open phase: up to its end if finite, else up to the confirmed time.
        """
        w = self.topology.window
        if w is None:
            return None
        reach = 2.0 if self.topology.confirm_previous_window else 1.0  # the confirming window before
        lo = self.next_periodic - reach * w
        for job in self._phase_jobs:
            lo = min(lo, events_needed_from(job.t0, job.t_end, job.t_min, self.topology))
        cur = self.phases.current
        if cur is not None and not cur.closed:
            if math.isfinite(cur.t_end):
                lo = min(lo, max(cur.t_start, cur.t_end - reach * w))
            else:
                lo = min(lo, max(cur.t_start, (confirmed or 0.0) - (reach + 1) * w))
        return lo - WINDOW_SLACK
