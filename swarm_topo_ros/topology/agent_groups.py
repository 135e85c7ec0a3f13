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
Pure numpy/scipy; times in s.
"""
from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from ..events import Events

__all__ = ["agent_groups"]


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
