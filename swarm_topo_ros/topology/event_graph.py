"""The encounter graph G_E of the paper (Sec. IV.B) and its shortest-path metric.

Vertices are encounter events; two events that share an agent are joined by an
edge of weight ``|t_i - t_j|`` (s).  The metric is the shortest-path distance,
in seconds.  Units: every distance returned here is in s.

Construction used here (exact, O(n) edges):

* For each agent, its events sorted by time form a chain; joining only
  time-consecutive events of each agent gives the same shortest paths as
  joining all pairs (a jump ``t_i -> t_k`` of one agent has the same length as
  the walk through the events in between, by the triangle equality on a line).
* Zero-weight edges (one agent with two events at the same time) are NOT stored:
  events joined by such an edge are at distance 0, so they are contracted into
  one vertex (connected components of the zero-weight edges).  Sparse graph
  code treats an absent entry as "no edge" and may drop explicit zeros, so
  storing zeros is fragile; contraction is exact.  Two contracted events have
  the same time, so every remaining edge has a weight > 0.
* Duplicate edges (two agents meeting twice in a row gives the same vertex
  pair from both agents' chains) are merged keeping the smallest weight; a
  COO -> CSR conversion would sum them.
* Events in different connected components are at distance ``inf``.

The **walk metric** (``walk_tau`` > 0; random-walk windows by default, ``TopologyParams.walk_metric_motions``)
weighs the link between two events of one agent by the root-mean-square displacement of a persistent random walk over
the time between them, divided by its speed
(:func:`.event_graph_kernels.walk_displacement`: about ``dt`` over straight runs, ``sqrt(2 tau dt)`` over
many): a random walker that met nobody for 10 s has wandered about 95 mm, not the 150 mm of path it walked,
so long gaps between encounters (a sparse part of the swarm) do not stretch the metric as much.  That
weight is concave in ``dt``, so the chain of consecutive events is no longer exact: each event is joined to
``links`` later events of each of its agents.

:func:`full_graph_dense` / :func:`brute_force_distances` build the literal
all-pairs construction for tests.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components, csgraph_from_dense, dijkstra, floyd_warshall

from ..events import Events
from .event_graph_kernels import event_graph_csr

__all__ = [
    "EventGraph",
    "build_event_graph",
    "full_graph_dense",
    "brute_force_distances",
]


@dataclass(frozen=True)
class EventGraph:
    """The contracted consecutive-event graph of n events.

    Attributes:
        n_events: number of events n.
        times: (n,) float64, event times, s.
        vertex: (n,) int64, the graph vertex of each event (events at
            distance 0 through a shared agent share a vertex).
        adjacency: (n_v, n_v) symmetric CSR matrix of edge weights, s; every
            stored weight is > 0 and each vertex pair is stored once per
            direction.
    """

    n_events: int
    times: np.ndarray
    vertex: np.ndarray
    adjacency: csr_matrix

    @property
    def n_vertices(self) -> int:
        """Number of graph vertices after contraction (<= n_events)."""
        return int(self.adjacency.shape[0])

    @property
    def n_edges(self) -> int:
        """Number of undirected edges stored."""
        return int(self.adjacency.nnz // 2)

    def distances(self, sources: np.ndarray, targets: np.ndarray | None = None) -> np.ndarray:
        """Shortest-path distances, s, from events ``sources`` to events ``targets``.

        Args:
            sources: (k,) int, event indices.
            targets: (m,) int event indices, or None for all n events.

        Returns:
            (k, m) float64 (m = n if ``targets`` is None); ``inf`` between
            events in different components, 0 on the event itself.
        """
        sources = np.asarray(sources, dtype=np.int64).reshape(-1)
        cols = self.vertex if targets is None else self.vertex[np.asarray(targets, dtype=np.int64).reshape(-1)]
        if sources.size == 0 or self.n_events == 0:
            return np.zeros((sources.size, cols.size))
        src_v, inverse = np.unique(self.vertex[sources], return_inverse=True)
        d = dijkstra(self.adjacency, directed=True, indices=src_v)
        d = np.atleast_2d(d)
        return d[np.ix_(inverse.reshape(-1), cols)]

    def distance_row(self, source: int) -> np.ndarray:
        """(n_v,) distances, s, from event ``source`` to every graph *vertex*.

        Index the result with :attr:`vertex` to get per-event distances.
        """
        return dijkstra(self.adjacency, directed=True, indices=int(self.vertex[source]))

    def components(self) -> tuple[int, np.ndarray]:
        """Connected components of the events: (count, (n,) int64 label per event)."""
        if self.n_events == 0:
            return 0, np.zeros(0, dtype=np.int64)
        k, lab = connected_components(self.adjacency, directed=False)
        return int(k), lab[self.vertex].astype(np.int64)


def build_event_graph(events: Events, walk_tau: float = 0.0, links: int = 1) -> EventGraph:
    """The exact O(n x links)-edge encounter graph of ``events`` (see module docstring), built in one compiled
    pass (:func:`.event_graph_kernels.event_graph_csr`).

    Args:
        events: n events (any order; duplicates allowed: they contract).
        walk_tau: 0 (the default) for the time metric; > 0 for the walk metric (see the module docstring):
            the random walk's mean run duration, s.
        links: later events of the same agent each event is joined to (1: consecutive events only; more
            only matter for the walk metric).

    Returns:
        The :class:`EventGraph` (with one link, at most 2n - #agents undirected edges; vertices numbered in
        the order of their first event, each row's columns ascending).
    """
    n = len(events)
    if n == 0:
        return EventGraph(0, np.zeros(0), np.zeros(0, dtype=np.int64), csr_matrix((0, 0)))
    vertex, indptr, indices, data = event_graph_csr(np.ascontiguousarray(events.a, dtype=np.int64),
                                                    np.ascontiguousarray(events.b, dtype=np.int64),
                                                    np.ascontiguousarray(events.t, dtype=np.float64),
                                                    float(walk_tau), int(links))
    n_v = indptr.size - 1
    adj = csr_matrix((data, indices, indptr), shape=(n_v, n_v))
    return EventGraph(n_events=n, times=events.t.copy(), vertex=vertex, adjacency=adj)


def full_graph_dense(events: Events) -> np.ndarray:
    """The literal all-pairs construction, for tests: O(n^2) memory.

    Returns:
        (n, n) float64: ``|t_i - t_j|`` (s) where events i != j share an agent
        (0 is a real edge of weight 0), ``inf`` where they do not and on the
        diagonal.
    """
    a, b, t = events.a, events.b, events.t
    share = (a[:, None] == a[None, :]) | (a[:, None] == b[None, :]) | (b[:, None] == a[None, :]) | (b[:, None] == b[None, :])
    w = np.abs(t[:, None] - t[None, :])
    g = np.where(share, w, np.inf)
    np.fill_diagonal(g, np.inf)
    return g


def brute_force_distances(events: Events) -> np.ndarray:
    """All-pairs shortest paths, s, of :func:`full_graph_dense` by Floyd-Warshall.

    The dense matrix is converted with ``null_value=inf`` so that weight-0
    edges are kept as explicit edges.  Returns (n, n) float64 with inf between
    components.
    """
    n = len(events)
    if n == 0:
        return np.zeros((0, 0))
    g = csgraph_from_dense(full_graph_dense(events), null_value=np.inf)
    return floyd_warshall(g, directed=False)
