"""Which windows an estimate computes, chosen from the event stream before any of them is (pure).

:func:`plan_estimate` gives the :class:`EstimatePlan` of :func:`~.pipeline.estimate`: the window
``[t0, t_end]`` (s), its length from the event rate (:func:`data_window`), the disjoint confirming window of
the same length just before it when the phase leaves room for it, and the span whose encounters test the
swarm's spread; :func:`events_needed_from` says how far back the estimate reads.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from ..defaults import MOTION_TAU_EXIT, TOPOLOGY, TopologyParams
from ..events import Events
from ..timebase import TIME_TOL

__all__ = ["EstimatePlan", "plan_estimate", "agent_event_time", "data_window", "events_needed_from",
           "walk_metric_motions_from"]


def walk_metric_motions_from(text: str) -> tuple[str, ...]:
    """``TopologyParams.walk_metric_motions`` from a comma-separated list ("RW"; "" = the paper's time metric
    everywhere), as a user gives it (a ROS parameter, a command-line option); ``ValueError`` naming a motion
    that is not NM, WF or RW."""
    motions = tuple(m.strip().upper() for m in str(text).split(",") if m.strip())
    bad = [m for m in motions if m not in MOTION_TAU_EXIT]
    if bad:
        raise ValueError(f"walk_metric_motions: unknown motion {', '.join(bad)} (NM, WF or RW; '' = the time "
                         "metric everywhere)")
    return tuple(dict.fromkeys(motions))


def _window(events: Events, params: TopologyParams, t_end: float | None) -> tuple[float, float]:
    if t_end is None:
        t_end = float(events.t.max()) if len(events) else 0.0
    if params.window is None:
        t0 = float(events.t.min()) if len(events) else t_end
        t0 = min(t0, t_end)
    else:
        t0 = t_end - float(params.window)
    return t0, float(t_end)


def agent_event_time(events: Events) -> float:
    """Mean time between two events of one agent, s: agents seen x span / (2 x events).

    Every event involves two agents, so n events over a span T give each of
    the A agents seen 2 n / A events, one every A T / (2 n) seconds.  inf
    with fewer than two events.
    """
    n = len(events)
    if n < 2:
        return math.inf
    span = float(events.t.max() - events.t.min())
    return events.n_agents_seen * span / (2.0 * n)


def data_window(events: Events, params: TopologyParams, t0: float, t1: float) -> float:
    """Start of the window chosen from the event stream inside [t0, t1] (s).

    ``params.window_agent_events`` x :func:`agent_event_time` of the events
    in [t0, t1], at least ``params.window_min`` and long enough to hold
    ``params.window_min_events`` events, at most t1 - t0; ``t0`` itself when
    the rule is off or the span is shorter than ``window_min``.
    """
    k = params.window_agent_events
    span = t1 - t0
    if k is None or not math.isfinite(span) or span <= params.window_min:
        return t0
    win = events.in_window(t0, t1)
    tau = agent_event_time(win)
    if not math.isfinite(tau):
        return t0
    w = max(params.window_min, k * tau)
    n = params.window_min_events
    if n and len(win) > n:
        w = max(w, t1 - float(np.sort(win.t)[-n]))
    elif n:
        w = span
    return t1 - min(span, w)


def events_needed_from(t0: float, t_end: float, t_min: float | None, params: TopologyParams = TOPOLOGY) -> float:
    """Earliest event time (s) :func:`estimate` may read for the window [t0, t_end]:
    with ``confirm_previous_window``, one more window length before ``t0``, with
    ``max_encounter_dispersion`` at least ``spread_span`` before ``t_end``, but not
    before ``t_min`` (the phase start)."""
    lo = t0 - (t_end - t0) if params.confirm_previous_window else t0
    if params.max_encounter_dispersion is not None:
        lo = min(lo, t_end - params.spread_span)
    return lo if t_min is None else max(float(t_min), lo)


@dataclass(frozen=True)
class EstimatePlan:
    """The windows :func:`estimate` computes (s), chosen from the events before any of them is computed.

    ``window`` = (t0, t1) with ``seed``; ``previous`` the confirming window
    (None: confirmation off or no room for it) with ``seed + 1``;
    ``boundary``: the wall-following rule applies; ``choose_s``: wall s spent
    choosing (added to the ``graph`` timing); ``agent_labels``: the groups of
    every encounter so far, per agent id (:func:`.agent_groups.run_labels`;
    None: only the windows' own encounters are known); ``growth``: under wall following, a confident
    confirming window with part of the primary's boundary confirms it
    (``TopologyParams.confirm_boundary_growth``, :func:`.significance.confirm`); ``merge``: in the
    interior, a confirming window with the same loops and more components confirms it
    (``TopologyParams.confirm_merged_components``); ``spread_from``: the start (s) of the span whose
    encounters test the swarm's spread (``TopologyParams.max_encounter_dispersion``; None: off);
    ``walk_tau``: the windows' graphs use the walk metric with this mean run duration (s; 0: the time
    metric; ``TopologyParams.walk_metric_motions``).
    """

    window: tuple[float, float]
    previous: tuple[float, float] | None
    seed: int
    boundary: bool
    confirm: bool
    choose_s: float = 0.0
    agent_labels: np.ndarray | None = None
    growth: bool = False
    merge: bool = False
    spread_from: float | None = None
    walk_tau: float = 0.0


def plan_estimate(events: Events, params: TopologyParams = TOPOLOGY, t_end: float | None = None, seed: int = 0,
                  *, t_min: float | None = None, motion: str | None = None,
                  agent_labels: np.ndarray | None = None) -> EstimatePlan:
    """The windows of ``estimate(events, params, t_end, seed, t_min=..., motion=..., agent_labels=...)``."""
    if params.nu not in (0, 1, 2):
        raise ValueError(f"nu must be 0, 1 or 2, got {params.nu}")
    if params.density_keep is not None and not (0.0 < params.density_keep <= 1.0 and params.density_k >= 1):
        raise ValueError(f"density_keep must be in (0, 1] and density_k >= 1, got {params.density_keep}, "
                         f"{params.density_k}")
    if not (math.isfinite(params.settle) and params.settle >= 0):
        raise ValueError(f"settle must be a finite number of seconds >= 0, got {params.settle}")
    if params.walk_metric_motions and not (math.isfinite(params.walk_tau) and params.walk_tau > 0
                                           and params.walk_links >= 1):
        raise ValueError(f"the walk metric needs walk_tau > 0 s and walk_links >= 1, got {params.walk_tau}, "
                         f"{params.walk_links}")
    lo, t1 = _window(events, params, t_end)
    first = float(events.t.min()) if len(events) else t1
    earliest = first if t_min is None else max(float(t_min), min(first, t1))
    if t_min is not None and params.settle > 0 and motion in params.settle_motions:
        earliest = max(earliest, min(t1, float(t_min) + params.settle))  # not before the swarm has spread
    lo = min(t1, max(lo, earliest))  # no window starts before the first event or the phase
    tic = time.perf_counter()
    full = motion is not None and motion in params.full_window_motions
    t0 = lo if full else data_window(events, params, lo, t1)
    choose_s = time.perf_counter() - tic
    boundary = motion is not None and motion in params.boundary_motions
    w = t1 - t0
    room = params.confirm_previous_window and w > 0 and t0 - w >= earliest - TIME_TOL
    spread = None if params.max_encounter_dispersion is None else min(t1, max(earliest, t1 - params.spread_span))
    return EstimatePlan((t0, t1), (t0 - w, t0) if room else None, int(seed), boundary,
                        bool(params.confirm_previous_window), choose_s, agent_labels,
                        bool(params.confirm_boundary_growth), bool(params.confirm_merged_components), spread,
                        float(params.walk_tau) if motion in params.walk_metric_motions else 0.0)
