"""Agent groups: which agents can share a component of free space, from their encounters alone.

Two agents that met are in the same connected component of the free space
(an encounter is a contact), and so, transitively, is every agent that met
either of them.  The connected components of the *agent graph* (vertices:
agents; one edge per encounter in a span of time) therefore refine the
physical components the agents are in: agents of two different groups may
share a component (they have not met yet, through anyone), agents of one
group always do.  So an interior estimate cannot have more physical
components than the groups its window's events belong to; a larger beta_0
is a gap in the encounter metric between sub-swarms that have not mixed
within the window (social), not a wall (:func:`~.significance.check_components`).

Only groups that hold at least ``min_fraction`` of the window's events count,
as the event-graph components the pipeline keeps (``min_component_fraction``).

The same holds over any span, the whole run included: agents that met once
share a component for good (components of free space do not change).
:func:`run_labels` gives the groups of every encounter up to a time (the
event store adds those of the events it has discarded, kept as labels), and :func:`history_groups` counts the window's groups by
them.  From a clustered
start every agent has met every other through someone within seconds, so a
beta_0 > 1 of the interior is then never a physical component.
Pure numpy/scipy; times in s.
"""
from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from ..events import Events

__all__ = ["agent_groups", "history_groups", "join_labels", "run_labels"]


def agent_groups(events: Events, span: tuple[float, float], window: tuple[float, float],
                 min_fraction: float) -> int:
    """Groups of the agent graph of the events in ``span`` (s) that hold at least ``min_fraction`` of the
    events in ``window`` (s, inside ``span``); 0 without window events."""
    win, spn = events.in_window(*window), events.in_window(*span)
    if len(win) == 0:
        return 0
    n = int(max(spn.b.max(initial=0), win.b.max())) + 1  # b is the larger id of each event
    graph = coo_matrix((np.ones(len(spn)), (spn.a, spn.b)), shape=(n, n))
    _k, label = connected_components(graph, directed=False)
    per_group = np.bincount(label[win.a])
    return int(np.count_nonzero(per_group >= min_fraction * len(win)))


def join_labels(a: np.ndarray, b: np.ndarray, prior: np.ndarray | None = None) -> np.ndarray:
    """(n_agents,) int64 group label per agent id: agents joined by an encounter ``(a[k], b[k])`` or by
    ``prior`` (earlier labels of the same kind) share one; ids never seen are groups of their own."""
    a = np.asarray(a, dtype=np.int64)
    b = np.asarray(b, dtype=np.int64)
    prior = np.zeros(0, dtype=np.int64) if prior is None else np.asarray(prior, dtype=np.int64)
    n = int(max(a.max(initial=-1), b.max(initial=-1), prior.size - 1)) + 1
    if n == 0:
        return np.zeros(0, dtype=np.int64)
    rows, cols = np.r_[a, np.arange(prior.size)], np.r_[b, prior]
    graph = coo_matrix((np.ones(rows.size), (rows, cols)), shape=(n, n))
    return connected_components(graph, directed=False)[1].astype(np.int64)


def run_labels(events: Events, t_end: float, prior: np.ndarray | None = None) -> np.ndarray:
    """:func:`join_labels` of the events with t <= ``t_end`` (s) and ``prior`` (e.g. the labels of events
    already discarded).

    Only events up to ``t_end`` count, so the labels of a window do not depend on which later tags
    happened to have arrived (a seed gives the same barcodes on any machine)."""
    sel = events.t <= t_end
    return join_labels(np.asarray(events.a)[sel], np.asarray(events.b)[sel], prior)


def history_groups(labels: np.ndarray, window: Events, min_fraction: float) -> int:
    """Groups of ``labels`` (per agent id, :func:`join_labels`) holding at least ``min_fraction`` of the
    events of ``window``; 0 without window events.  An agent id beyond ``labels`` is a group of its own."""
    if len(window) == 0:
        return 0
    labels = np.asarray(labels, dtype=np.int64)
    a = np.asarray(window.a, dtype=np.int64)
    known = a < labels.size
    lab = labels.size + a  # unknown ids: groups of their own
    lab[known] = labels[a[known]]
    _, per_group = np.unique(lab, return_counts=True)
    return int(np.count_nonzero(per_group >= min_fraction * len(window)))
