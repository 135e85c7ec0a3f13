"""Lazy witness complex, javaPlex definition (de Silva & Carlsson 2004).

Given a landmark-to-witness distance matrix ``D`` (n_l, n_w) in s and an
integer ``nu`` in {0, 1, 2}:

* ``m_w`` = distance from witness w to its nu-th nearest landmark
  (``m_w = 0`` for ``nu = 0``);
* the edge ``[a, b]`` enters at
  ``E[a, b] = max(0, min_w (max(D[a, w], D[b, w]) - m_w))``;
* every vertex enters at 0, and the complex is the flag (clique) complex of
  these edges (a simplex enters when its last edge does).

``inf`` entries are allowed: a witness in another component does not see the
landmark, and a pair no witness sees with finite distances never enters
(``E = inf``).  This is NOT gudhi's ``WitnessComplex``/``StrongWitnessComplex``
(those are not flag complexes).
"""
from __future__ import annotations

import numpy as np

from .witness_kernels import lazy_witness_minmax, witness_offsets

__all__ = ["nu_distance", "lazy_witness_edges", "lazy_witness_edges_bruteforce", "distinct_witnesses"]


def distinct_witnesses(points: np.ndarray) -> np.ndarray:
    """Positions (sorted, int64) of the first witness at each distinct point of ``points`` (n_w,) int
    (e.g. the event graph's vertex of each witness event).

    Witnesses at one point have the same distance to every landmark, so the same column of ``D``: each
    edge value is a minimum over witnesses, and dropping a repeated column changes no value.  Events of
    one agent at one time step are one vertex of the event graph (10-17 % of a window's events on D1-D3)."""
    _, first = np.unique(np.asarray(points).reshape(-1), return_index=True)
    return np.sort(first).astype(np.int64)


def nu_distance(dist: np.ndarray, nu: int) -> np.ndarray:
    """m_w: distance, s, from each witness to its nu-th nearest landmark.

    Args:
        dist: (n_l, n_w) landmark-to-witness distances, s.
        nu: 0, 1 or 2 (0 gives zeros; nu > n_l gives inf).

    Returns:
        (n_w,) float64.
    """
    n_l, n_w = dist.shape
    if nu < 0:
        raise ValueError(f"nu must be >= 0, got {nu}")
    if nu == 0:
        return np.zeros(n_w)
    if nu > n_l:
        return np.full(n_w, np.inf)
    return np.partition(dist, nu - 1, axis=0)[nu - 1].astype(np.float64)


def lazy_witness_edges(dist: np.ndarray, nu: int = 1) -> np.ndarray:
    """Entry values of the lazy witness edges.

    Args:
        dist: (n_l, n_w) landmark-to-witness distances, s (inf allowed).
        nu: the lazy witness parameter (0, 1, 2).

    Returns:
        (n_l, n_l) float64 symmetric matrix of edge filtration values, s; 0 on
        the diagonal; ``inf`` for pairs never witnessed.
    """
    dist = np.asarray(dist, dtype=np.float64)
    n_l, n_w = dist.shape
    edges = np.full((n_l, n_l), np.inf)
    if n_l:
        np.fill_diagonal(edges, 0.0)
    if n_l < 2 or n_w == 0:
        return edges
    # F[a, w] = D[a, w] - m_w; max(D_a, D_b) - m = max(F_a, F_b).  Where
    # D = inf the witness does not see the landmark: F = inf (never nan: for
    # nu <= 2 a witness seeing two landmarks has a finite m_w, and one seeing
    # fewer contributes nothing finite).
    if nu in (1, 2) and nu <= n_l and not np.isnan(dist).any():
        _, f = witness_offsets(np.ascontiguousarray(dist), nu)  # the same numbers, compiled
    else:
        m = nu_distance(dist, nu)
        with np.errstate(invalid="ignore"):
            f = dist - m[None, :]
        f[~np.isfinite(dist)] = np.inf
        f[np.isnan(f)] = np.inf
    edges = lazy_witness_minmax(np.ascontiguousarray(f))
    np.maximum(edges, 0.0, out=edges)
    np.fill_diagonal(edges, 0.0)
    return edges


def lazy_witness_edges_bruteforce(dist: np.ndarray, nu: int = 1) -> np.ndarray:
    """The definition as a literal triple loop (tests only; O(n_l^2 n_w) Python)."""
    dist = np.asarray(dist, dtype=np.float64)
    n_l, n_w = dist.shape
    m = []
    for w in range(n_w):
        col = sorted(dist[:, w].tolist())
        m.append(0.0 if nu == 0 else (col[nu - 1] if nu <= n_l else np.inf))
    edges = np.full((n_l, n_l), np.inf)
    for a in range(n_l):
        edges[a, a] = 0.0
        for b in range(a + 1, n_l):
            best = np.inf
            for w in range(n_w):
                da, db = dist[a, w], dist[b, w]
                if np.isinf(da) or np.isinf(db):
                    continue
                best = min(best, max(da, db) - m[w])
            val = max(0.0, best) if np.isfinite(best) else np.inf
            edges[a, b] = edges[b, a] = val
    return edges
