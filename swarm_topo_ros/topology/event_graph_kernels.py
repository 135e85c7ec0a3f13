"""The event graph's construction as one compiled pass (numba): agent chains, contraction, CSR; the walk
metric's link weight (:func:`walk_displacement`).

:func:`event_graph_csr` builds the graph :mod:`.event_graph` describes (its module docstring has the
rules) from the event arrays: each agent's events in time order form a chain, zero-weight links contract
(events of one agent at one time are one vertex), and each remaining vertex pair keeps its smallest
weight.  The scipy construction it replaces (two ``lexsort``, a ``connected_components`` for the
contraction, COO -> CSR with its duplicate sum and index sort) cost about 3 ms a 3,000-event window,
most of it in scipy's per-call checks; this is one pass over the events and one over the links.  The
result is the same arrays: vertex numbers in the order of each vertex's first event (the numbering
scipy's ``connected_components`` gives), each row's columns ascending, the same float64 weights
(test/topology/test_event_graph.py compares them).  Times in s.
"""
from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["event_graph_csr", "walk_displacement"]


@njit(cache=True, nogil=True)
def _root(parent: np.ndarray, i: int) -> int:
    """Root of ``i`` in the union-find forest ``parent``, halving the path on the way."""
    while parent[i] != i:
        parent[i] = parent[parent[i]]
        i = parent[i]
    return i


@njit(cache=True, nogil=True, inline="always")
def walk_displacement(dt: float, tau: float) -> float:
    """The root-mean-square displacement of a persistent random walk over ``dt`` s, over its speed (s):
    ``sqrt(2 tau (dt - tau (1 - exp(-dt / tau))))``, runs of mean duration ``tau`` s in uniformly random
    directions (the mean squared displacement of a 2-D run-and-tumble walk).  About ``dt`` for
    ``dt << tau`` (straight runs), about ``sqrt(2 tau dt)`` for ``dt >> tau`` (diffusion); ``dt`` itself
    when ``tau`` is 0 (the time metric)."""
    if tau <= 0.0:
        return dt
    return np.sqrt(2.0 * tau * (dt - tau * (1.0 - np.exp(-dt / tau))))


@njit(cache=True, nogil=True)
def event_graph_csr(a: np.ndarray, b: np.ndarray, t: np.ndarray, tau: float = 0.0, links: int = 1):
    """The contracted event graph of n events.

    Args:
        a, b: (n,) int64 agent ids of each event.
        t: (n,) float64 event times, s (any order).
        tau: 0 for the time metric (weight ``|t_i - t_j|``); > 0 for the walk metric, the weight
            :func:`walk_displacement` of the time between the two events (``tau``: the walk's mean run
            duration, s).
        links: each event is joined to this many later events of each of its agents (1: the chain of
            consecutive events, exact for the time metric; the walk metric is concave in time, so a direct
            link is shorter than the chain through the events between).

    Returns:
        (vertex (n,) int64: each event's graph vertex, numbered in the order of the vertices' first
        events; indptr (n_v + 1,) int32, indices (nnz,) int32, data (nnz,) float64: the symmetric CSR
        adjacency, each row's columns ascending, every weight > 0 (s)).
    """
    n = t.size
    # each agent's events by time, ties by event order: the (agent, time, slot) order of lexsort
    agent = np.concatenate((a, b))
    ev = np.concatenate((np.arange(n), np.arange(n)))
    tt = np.concatenate((t, t))
    by_t = np.argsort(tt, kind="mergesort")
    by_agent = by_t[np.argsort(agent[by_t], kind="mergesort")]
    m = 2 * n
    # contraction: events joined by a zero-weight link share a vertex
    parent = np.arange(n)
    for k in range(m - 1):
        p, q = by_agent[k], by_agent[k + 1]
        if agent[p] == agent[q] and tt[q] - tt[p] == 0.0:
            rp, rq = _root(parent, ev[p]), _root(parent, ev[q])
            if rp != rq:
                if rp < rq:
                    parent[rq] = rp
                else:
                    parent[rp] = rq
    vertex = np.empty(n, dtype=np.int64)
    label = np.full(n, -1, dtype=np.int64)
    n_v = 0
    for i in range(n):
        r = _root(parent, i)
        if label[r] < 0:
            label[r] = n_v
            n_v += 1
        vertex[i] = label[r]
    # links of positive weight between vertices, both directions, then each row sorted and deduplicated
    deg = np.zeros(n_v + 1, dtype=np.int64)
    for k in range(m - 1):
        p = by_agent[k]
        for j in range(k + 1, min(m, k + 1 + links)):  # the next ``links`` events of the agent
            q = by_agent[j]
            if agent[q] != agent[p]:
                break
            if tt[q] - tt[p] != 0.0:
                deg[vertex[ev[p]] + 1] += 1
                deg[vertex[ev[q]] + 1] += 1
    for v in range(n_v):
        deg[v + 1] += deg[v]
    fill = deg[:-1].copy()
    col = np.empty(deg[n_v], dtype=np.int64)
    wt = np.empty(deg[n_v])
    for k in range(m - 1):
        p = by_agent[k]
        for j in range(k + 1, min(m, k + 1 + links)):
            q = by_agent[j]
            if agent[q] != agent[p]:
                break
            dt = tt[q] - tt[p]
            if dt != 0.0:
                w = walk_displacement(dt, tau)
                u, v = vertex[ev[p]], vertex[ev[q]]
                col[fill[u]], wt[fill[u]] = v, w
                fill[u] += 1
                col[fill[v]], wt[fill[v]] = u, w
                fill[v] += 1
    indptr = np.zeros(n_v + 1, dtype=np.int32)
    out = 0
    for v in range(n_v):
        lo, hi = deg[v], deg[v + 1]
        for i in range(lo + 1, hi):  # insertion sort by column, then weight (a row holds a few links)
            c, x = col[i], wt[i]
            j = i - 1
            while j >= lo and (col[j] > c or (col[j] == c and wt[j] > x)):
                col[j + 1], wt[j + 1] = col[j], wt[j]
                j -= 1
            col[j + 1], wt[j + 1] = c, x
        last = -1
        for i in range(lo, hi):  # the smallest weight of each column (out <= i: compacted in place)
            if col[i] != last:
                last = col[i]
                col[out], wt[out] = col[i], wt[i]
                out += 1
        indptr[v + 1] = out
    return vertex, indptr, col[:out].astype(np.int32), wt[:out].copy()
