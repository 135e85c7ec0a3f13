"""The encounter-complex pipeline (paper Sec. IV, V.A; Fig. 5).

``estimate(events)``:

1. window: events with ``t_end - W <= t <= t_end`` (s), W chosen from the
   event stream within ``window`` (:func:`data_window`);
2. the event graph of ALL window events and its shortest-path metric (s);
3. components of the event graph holding < ``min_component_fraction`` of the
   window events are dropped (:func:`component_filter`); ``n_events``
   witnesses, a seeded uniform subsample of the remaining events (or of
   their densest fraction, ``density_keep``: :mod:`.density`);
4. ``n_landmarks`` maxmin landmarks among the witnesses, distances measured
   on the full window graph (never on a subgraph of the witnesses);
5. lazy witness edges (nu) with every witness, flag complex, persistence;
6. Betti numbers, verdict and confidence by the rule of :mod:`.significance`,
   applied to each connected component of the landmark complex with that
   component's own filtration range, confirmed on the disjoint window before
   (docs/significance.md).

The result is a :class:`~.estimate_record.TopologyEstimate`.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..defaults import TOPOLOGY, TopologyParams
from ..events import Events
from .agent_groups import agent_groups, history_groups
from .density import density_core
from .estimate_plan import EstimatePlan, agent_event_time, data_window, events_needed_from, plan_estimate
from .estimate_record import TopologyEstimate
from .event_graph import EventGraph, build_event_graph
from .landmarks import maxmin_landmarks
from .persistence import flag_persistence, window_persistence
from .significance import (
    CONFIDENT,
    ComponentBars,
    Significance,
    check_components,
    check_spread,
    confirm,
    floor_fraction,
    judge,
    known_components,
    vote,
    vote_decided,
)
from .spread import encounter_dispersion
from .witness import distinct_witnesses, lazy_witness_edges

__all__ = ["EstimatePlan", "estimate", "plan_estimate", "estimate_window", "combine_estimate",
           "estimate_planned", "needs_confirming", "component_filter", "agent_event_time", "data_window",
           "events_needed_from"]

STAGES = ("graph", "maxmin", "witness", "persistence")


def component_filter(graph, min_fraction: float) -> tuple[np.ndarray, int]:
    """Events of the event-graph components that hold at least ``min_fraction`` of the events.

    A pair (or a handful) of agents that meet only each other during the
    window forms a tiny connected component of the event graph: a true
    infinite H0 bar of the encounter complex, but a feature of the swarm, not
    of the arena.  Components holding fewer than ``min_fraction * n`` of the
    window's n events are dropped before witnesses and landmarks are chosen
    (scale-free: a fraction of the events).  ``min_fraction = 0`` keeps all.

    Returns:
        (sorted int64 indices of the kept events, number of kept components).
    """
    n = graph.n_events
    if n == 0:
        return np.zeros(0, dtype=np.int64), 0
    k, lab = graph.components()
    sizes = np.bincount(lab, minlength=k)
    big = sizes >= min_fraction * n
    if not big.any():  # keep the largest one rather than nothing
        big[np.argmax(sizes)] = True
    return np.flatnonzero(big[lab]).astype(np.int64), int(big.sum())


@dataclass(frozen=True)
class _WindowGraph:
    """What every subsample of one window shares: its events, their graph, the kept events (pool) and
    those the witnesses are drawn from (core: the pool, or its densest fraction, ``density_keep``)."""

    events: Events
    graph: EventGraph
    pool: np.ndarray
    n_comp_kept: int
    core: np.ndarray


def _window_graph(events: Events, params: TopologyParams, t0: float, t1: float, walk_tau: float = 0.0
                  ) -> _WindowGraph:
    win = events.in_window(t0, t1)
    graph = build_event_graph(win, walk_tau, params.walk_links if walk_tau > 0 else 1)
    pool, n_comp_kept = component_filter(graph, params.min_component_fraction)
    core = pool if params.density_keep is None else density_core(graph, pool, params.density_k, params.density_keep)
    return _WindowGraph(win, graph, pool, n_comp_kept, core)


def _estimate_window(events: Events, params: TopologyParams, t0: float, t1: float, seed: int,
                     boundary: bool = False, span: tuple[float, float] | None = None,
                     agent_labels: np.ndarray | None = None, shared: _WindowGraph | None = None,
                     spread_from: float | None = None, walk_tau: float = 0.0) -> TopologyEstimate:
    """The pipeline on the events of [t0, t1] (s), judged by :func:`.significance.judge` (not confirmed);
    an interior estimate also by :func:`.significance.check_components` with the agent groups of the
    events in ``span`` (s; default [t0, t1]), or of the whole run's encounters (``agent_labels``, per
    agent id, from :func:`.agent_groups.run_labels`) when given.  ``shared``: the window's graph, built
    once for all of its subsamples (its time is counted where it was built).  ``spread_from`` (s): an
    interior estimate is also judged by :func:`.significance.check_spread` on the encounters of
    ``[spread_from, t1]`` (None: not).  ``walk_tau`` (s): the graph's walk metric (0: the time metric)."""
    timings = {s: 0.0 for s in STAGES}
    tic = time.perf_counter()
    wg = shared if shared is not None else _window_graph(events, params, t0, t1, walk_tau)
    win, graph, pool, n_comp_kept, core = wg.events, wg.graph, wg.pool, wg.n_comp_kept, wg.core
    n_win = len(win)
    timings["graph"] = time.perf_counter() - tic

    rng = np.random.default_rng(seed)
    if params.n_events is not None and core.size > params.n_events:
        witnesses = np.sort(rng.choice(core, size=params.n_events, replace=False))
    else:
        witnesses = core

    tic = time.perf_counter()
    lm = maxmin_landmarks(graph, witnesses, params.n_landmarks, seed=seed)
    timings["maxmin"] = time.perf_counter() - tic

    tic = time.perf_counter()
    distinct = distinct_witnesses(graph.vertex[witnesses])
    # np.take keeps the rows C-contiguous (``lm.distances[:, distinct]`` would be Fortran-ordered and be copied
    # again for the compiled loops: 19.6 against 18.5 ms for the stage on a D3 window)
    edges = lazy_witness_edges(lm.distances if distinct.size == witnesses.size
                               else np.take(lm.distances, distinct, axis=1), params.nu)
    timings["witness"] = time.perf_counter() - tic

    tic = time.perf_counter()
    if params.per_component:
        barcode, comps = window_persistence(edges)
    else:
        barcode = flag_persistence(edges)
        comps = [barcode]
    bars = [ComponentBars.from_barcode(bc) for bc in comps]
    sig = judge(bars, int(pool.size), int(lm.index.size), params, boundary=boundary)
    known = params.components_from_agent_groups and len(bars) == 1
    if not boundary and params.physical_components and (sig.betti[0] > 1 or known):
        groups = (agent_groups(events, span or (t0, t1), (t0, t1), params.min_component_fraction)
                  if agent_labels is None else history_groups(agent_labels, win, params.min_component_fraction))
        if known and groups == 1:  # one component, known from the encounters: judge the H1 bars alone
            sig = judge(known_components(bars), int(pool.size), int(lm.index.size), params)
        else:
            sig = check_components(sig, groups, len(bars) if params.join_met_pieces else None)
    if not boundary and spread_from is not None:
        sig = check_spread(sig, encounter_dispersion(events, spread_from, t1), params.max_encounter_dispersion)
    # threshold reported: the floor of the component with the most bars (the largest)
    main = max(comps, key=lambda bc: bc.h0.shape[0] + bc.h1.shape[0], default=barcode)
    threshold = floor_fraction(main.filtration_end, params, boundary) * main.filtration_end
    timings["persistence"] = time.perf_counter() - tic

    return TopologyEstimate(
        betti=sig.betti,
        barcode=barcode,
        threshold=threshold,
        filtration_end=barcode.filtration_end,
        window=(t0, t1),
        n_events_window=n_win,
        n_events_used=int(witnesses.size),
        n_landmarks=int(lm.index.size),
        nu=params.nu,
        landmark_index=witnesses[lm.index],
        landmark_distances=lm.distances[:, lm.index],
        edges=edges,
        covering_radius=lm.covering_radius if witnesses.size else 0.0,
        timings=timings,
        witness_distances=lm.distances,
        n_components_kept=n_comp_kept,
        n_events_kept=int(pool.size),
        verdict=sig.verdict,
        confidence=sig.confidence,
        reasons=list(sig.reasons),
        significance=sig,
    )


def estimate_window(events: Events, params: TopologyParams, plan: EstimatePlan, previous: bool = False
                    ) -> TopologyEstimate:
    """One window of ``plan`` (the confirming one with ``previous``), judged but not confirmed.

    With ``params.subsamples`` = k > 1 the window is estimated on subsample seeds ``s, s + 2, ...``
    (s = ``plan.seed``, + 1 for the confirming window: the two windows never share a seed) until
    :func:`.significance.vote_decided`, and the vote is the window's judgment: the estimate returned is
    the subsample that carries it, with the vote's verdict, the summed timings of every subsample computed
    (the window's graph is built once for all of them) and their Betti numbers in ``subsample_betti``.
    """
    window = plan.previous if previous else plan.window
    if window is None:
        raise ValueError("the plan has no confirming window")
    # the agents' encounters over both windows tell which of them share a component of free space
    span = ((plan.previous or plan.window)[0], plan.window[1])
    k, need = int(params.subsamples), params.subsample_quorum
    ests: list[TopologyEstimate] = []
    sigs: list[Significance] = []
    shared, graph_s = None, 0.0
    if k > 1:  # the subsamples share the window's graph
        tic = time.perf_counter()
        shared = _window_graph(events, params, window[0], window[1], plan.walk_tau)
        graph_s = time.perf_counter() - tic
    while not sigs or not vote_decided(sigs, k, need):
        seed = plan.seed + int(previous) + 2 * len(ests)
        ests.append(_estimate_window(events, params, window[0], window[1], seed, plan.boundary, span,
                                     plan.agent_labels, shared, None if previous else plan.spread_from,
                                     plan.walk_tau))
        sigs.append(_sig(ests[-1]))
    if k == 1:
        return ests[0]
    i, sig = vote(sigs, k, need)
    est = ests[i]
    timings = {name: sum(e.timings.get(name, 0.0) for e in ests) for name in est.timings}
    timings["graph"] += graph_s
    est.verdict, est.confidence, est.reasons, est.significance = sig.verdict, sig.confidence, list(sig.reasons), sig
    est.timings, est.subsample_betti = timings, [e.betti for e in ests]
    return est


def _sig(est: TopologyEstimate) -> Significance:
    assert est.significance is not None  # _estimate_window always judges
    return est.significance


def needs_confirming(plan: EstimatePlan, est: TopologyEstimate) -> bool:
    """Whether ``plan``'s confirming window can change its estimate ``est`` (of the primary window): only a
    confident estimate can be confirmed or demoted (:func:`.significance.confirm` keeps every reason of an
    undetermined one, and an undetermined verdict always has one), so an undetermined one is final and its
    confirming window is not computed, nor, when it was computed beside it, used."""
    return plan.previous is not None and _sig(est).verdict == CONFIDENT


def combine_estimate(plan: EstimatePlan, est: TopologyEstimate, prev: TopologyEstimate | None) -> TopologyEstimate:
    """The estimate of ``plan`` from its windows' estimates (``prev``: the confirming one, or None; ignored
    when :func:`needs_confirming` is False: an undetermined primary stays as it is)."""
    est.timings["graph"] += plan.choose_s
    if not plan.confirm:
        return est
    if plan.previous is not None and not needs_confirming(plan, est):
        return est  # undetermined before confirmation: final
    if prev is not None:
        est.timings["confirm"] = sum(prev.timings.values())
        est.previous_window = prev.window
        est.previous_betti = prev.betti
        est.previous = prev
    assert est.significance is not None  # _estimate_window always judges
    sig = confirm(est.significance, None if prev is None else prev.significance, plan.boundary and plan.growth,
                  not plan.boundary and plan.merge)
    est.verdict, est.confidence, est.reasons, est.significance = sig.verdict, sig.confidence, list(sig.reasons), sig
    return est


def estimate(
    events: Events,
    params: TopologyParams = TOPOLOGY,
    t_end: float | None = None,
    seed: int = 0,
    *,
    t_min: float | None = None,
    motion: str | None = None,
    agent_labels: np.ndarray | None = None,
) -> TopologyEstimate:
    """Persistent topology of the encounter complex of ``events``, with its verdict and confidence.

    The window ends at ``t_end`` and starts no earlier than ``t_end -
    params.window`` nor ``t_min``; inside that, its length follows the event
    stream (:func:`data_window`), except under a motion of
    ``params.full_window_motions`` (WF), which uses all of it.  The result is
    judged by :func:`.significance.judge` and, with
    ``params.confirm_previous_window``, a confident result is confirmed on the disjoint
    window of the same length just before (:func:`.significance.confirm`; seed + 1 there),
    which must start at or after ``t_min`` (the phase start; None: the first event); an
    undetermined one is final (:func:`needs_confirming`).
    The steps are :func:`plan_estimate`, :func:`estimate_window` for each
    window (independent: they may run in parallel) and :func:`combine_estimate`.

    Args:
        events: all encounter events (times in s).
        params: n_events, n_landmarks, nu, window (s), the significance rule.
        t_end: end of the window, s (default: the last event time).
        seed: seeds the witness subsample and the first maxmin landmark.
        t_min: earliest time any window may start, s (e.g. the controller phase's start).
        motion: the motion model of the window (``NM``/``WF``/``RW``; None: not known).
        agent_labels: the groups of every encounter of the run so far, per agent id
            (:meth:`.event_store.EventStore.agent_labels`); None: only the windows' own encounters.

    Returns:
        :class:`TopologyEstimate`.  No events in the window gives betti (0, 0)
        and verdict undetermined; fewer distinct events than ``n_landmarks``
        uses them all as landmarks.
    """
    return estimate_planned(events, params, plan_estimate(events, params, t_end, seed, t_min=t_min, motion=motion,
                                                          agent_labels=agent_labels))


def estimate_planned(events: Events, params: TopologyParams, plan: EstimatePlan) -> TopologyEstimate:
    """:func:`estimate` of ``plan`` (from :func:`plan_estimate` with the same ``params``), one window after
    the other."""
    est = estimate_window(events, params, plan)
    prev = estimate_window(events, params, plan, previous=True) if needs_confirming(plan, est) else None
    return combine_estimate(plan, est, prev)
