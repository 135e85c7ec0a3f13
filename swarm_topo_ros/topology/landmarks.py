"""Maxmin landmark selection on the event graph (de Silva & Carlsson 2004).

The first landmark is a seeded uniform pick among the candidates; each next
landmark is the candidate whose distance to the nearest landmark chosen so far
is largest (the first maximum on ties).  Each pick costs one Dijkstra on the
graph (O(E log V); one compiled loop, :func:`.kernels.maxmin_rows`), so the
n x n distance matrix is never formed; the Dijkstra rows, restricted to the
candidates, are the landmark-to-witness distance matrix used by the lazy
witness complex.

``inf`` is handled naturally: a candidate in a component that holds no
landmark yet has min-distance ``inf`` and is picked next, so every connected
component receives a landmark before any component gets a second one (as long
as there are enough landmarks).  Distances are in s.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .event_graph import EventGraph
from .kernels import maxmin_rows

__all__ = ["Landmarks", "maxmin_landmarks", "maxmin_from_matrix"]


@dataclass(frozen=True)
class Landmarks:
    """Result of maxmin selection.

    Attributes:
        index: (n_l,) int64, positions of the landmarks in the candidate array
            (in selection order).
        distances: (n_l, m) float64, s: distance from each landmark to each of
            the m candidates (``inf`` across components).
        min_distance: (m,) float64, s: distance of each candidate to its
            nearest landmark; its maximum is the covering radius.
        pick_radius: (n_l,) float64, s: min-distance of each landmark to the
            previous ones at the time it was picked (``inf`` for the first one
            and for the first one of each new component); non-increasing
            after the infinite entries.
    """

    index: np.ndarray
    distances: np.ndarray
    min_distance: np.ndarray
    pick_radius: np.ndarray

    @property
    def covering_radius(self) -> float:
        """max over candidates of the distance to the nearest landmark, s."""
        return float(self.min_distance.max()) if self.min_distance.size else 0.0


def maxmin_landmarks(
    graph: EventGraph,
    candidates: np.ndarray,
    n_landmarks: int,
    seed: int = 0,
) -> Landmarks:
    """Maxmin landmarks among events ``candidates`` using graph distances.

    Args:
        graph: the event graph of the whole window (distances are measured on
            it, not on a subgraph of the candidates).
        candidates: (m,) int event indices into the graph's events.
        n_landmarks: wanted number of landmarks.  Fewer are returned if the
            candidates hold fewer distinct points (selection stops when every
            candidate is at distance 0 from a landmark).
        seed: seeds the uniform choice of the first landmark.

    Returns:
        :class:`Landmarks` with ``distances`` of shape (n_l, m).
    """
    candidates = np.asarray(candidates, dtype=np.int64).reshape(-1)
    m = candidates.size
    if m == 0 or n_landmarks <= 0:
        return Landmarks(np.zeros(0, dtype=np.int64), np.zeros((0, m)), np.full(m, np.inf), np.zeros(0))
    cand_v = np.ascontiguousarray(graph.vertex[candidates], dtype=np.int64)
    first = int(np.random.default_rng(seed).integers(m))
    adj = graph.adjacency
    index, rows, mind, radius = maxmin_rows(adj.indptr, adj.indices, np.asarray(adj.data, dtype=np.float64),
                                            cand_v, first, int(n_landmarks))
    return Landmarks(index=index, distances=rows, min_distance=mind, pick_radius=radius)


def maxmin_from_matrix(dist: np.ndarray, n_landmarks: int, first: int = 0) -> np.ndarray:
    """Maxmin on a full (m, m) distance matrix (reference for tests and small inputs).

    Args:
        dist: (m, m) symmetric distances, inf allowed.
        n_landmarks: wanted count (stops early if all remaining points are at 0).
        first: index of the first landmark.

    Returns:
        (n_l,) int64 landmark indices in selection order.
    """
    dist = np.asarray(dist, dtype=np.float64)
    m = dist.shape[0]
    if m == 0 or n_landmarks <= 0:
        return np.zeros(0, dtype=np.int64)
    index = [int(first)]
    mind = dist[first].copy()
    while len(index) < n_landmarks:
        nxt = int(np.argmax(mind))
        if mind[nxt] <= 0.0:
            break
        index.append(nxt)
        np.minimum(mind, dist[nxt], out=mind)
    return np.asarray(index, dtype=np.int64)
