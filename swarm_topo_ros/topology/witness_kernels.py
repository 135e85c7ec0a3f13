"""The lazy witness complex's compiled loops (numba): each witness's nu-distance and offsets, and the edge
values ``min_w max(f[a, w], f[b, w])`` pruned exactly by cells of witnesses.

The same floats as the numpy definitions (test/topology/test_kernels.py): min and max of float64 are exact,
whatever the order.  Distances in s.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from ..bucket_order import bucket_order

__all__ = ["WITNESS_CELLS", "witness_offsets", "lazy_witness_minmax"]


@njit(cache=True, nogil=True)
def witness_offsets(dist: np.ndarray, nu: int):
    """Each witness's nu-distance and the lazy witness offsets, in two passes over the rows.

    Args:
        dist: (n_l, n_w) float64, C-contiguous, landmark-to-witness distances, s (inf allowed, no nan).
        nu: 1 or 2, at most n_l.

    Returns:
        (m (n_w,) the nu-th smallest distance of each witness, as ``np.partition`` gives it (ties count
        apart); f (n_l, n_w) ``dist - m``, inf where ``dist`` is not finite or the difference is nan).
        At n_l 200 / n_w 3000 numpy's partition down the columns of a row-major matrix and the masks took
        10.6 ms, this 1.5 ms (one micro-benchmark, on a loaded machine).
    """
    n_l, n_w = dist.shape
    m1 = np.full(n_w, np.inf)
    m2 = np.full(n_w, np.inf)
    for a in range(n_l):
        row = dist[a]
        for w in range(n_w):
            x = row[w]
            if x < m1[w]:
                m2[w] = m1[w]
                m1[w] = x
            elif x < m2[w]:
                m2[w] = x
    m = m1 if nu == 1 else m2
    f = np.empty((n_l, n_w))
    for a in range(n_l):
        row = dist[a]
        for w in range(n_w):
            x = row[w]
            if x == np.inf or x == -np.inf:
                f[a, w] = np.inf
            else:
                y = x - m[w]
                f[a, w] = np.inf if y != y else y
    return m, f


#: Cells the witnesses are grouped into for :func:`lazy_witness_minmax`: the Voronoi cells of the first
#: landmarks in maxmin order (a well-spread subset).  Measured on D3 windows (n_l 200, n_w 600-2,700): 24-48
#: cells gave the stage 3.6-4.8x faster than scanning every witness of every pair, 16 cells 2.3-3.7x.
WITNESS_CELLS = 32


@njit(cache=True, nogil=True, inline="always")
def _min_of_max(m: float, x: float, y: float) -> float:
    """``min(m, max(x, y))`` (no nan)."""
    z = x if x > y else y
    return z if z < m else m


@njit(cache=True, nogil=True, inline="always")
def _minmax_range(fa: np.ndarray, fb: np.ndarray, lo: int, hi: int, best: float) -> float:
    """``min(best, min_{lo <= w < hi} max(fa[w], fb[w]))``: four independent min chains (the core
    waits on one chain's comparisons), the same min of the same maxima."""
    m0, m1, m2, m3 = best, np.inf, np.inf, np.inf
    w = lo
    while w + 3 < hi:
        m0 = _min_of_max(m0, fa[w], fb[w])
        m1 = _min_of_max(m1, fa[w + 1], fb[w + 1])
        m2 = _min_of_max(m2, fa[w + 2], fb[w + 2])
        m3 = _min_of_max(m3, fa[w + 3], fb[w + 3])
        w += 4
    while w < hi:
        m0 = _min_of_max(m0, fa[w], fb[w])
        w += 1
    m0 = m1 if m1 < m0 else m0
    m2 = m3 if m3 < m2 else m2
    return m2 if m2 < m0 else m0


@njit(cache=True, nogil=True)
def _witness_cells(f: np.ndarray, n_cells: int):
    """The witnesses grouped by their nearest among the first ``n_cells`` landmarks (rows of ``f``; the first
    minimum of ``f[:n_cells, w]``, the same landmark as the nearest by distance since ``f`` is a distance
    less a constant per witness).

    Returns:
        (g (n_l, n_w): the columns of ``f`` in cell order, starts (n_cells + 1,) int64: cell k is columns
        ``starts[k]:starts[k + 1]`` of ``g``, low (n_l, n_cells): each row's minimum over each cell, inf
        for an empty one).
    """
    n_l, n_w = f.shape
    cell = np.zeros(n_w, dtype=np.int64)
    for w in range(n_w):
        best, c = f[0, w], 0
        for a in range(1, n_cells):
            if f[a, w] < best:
                best, c = f[a, w], a
        cell[w] = c
    starts, order = bucket_order(cell, n_cells)
    g = np.empty((n_l, n_w))
    low = np.empty((n_l, n_cells))
    for a in range(n_l):
        for k in range(n_cells):
            m = np.inf
            for j in range(starts[k], starts[k + 1]):
                x = f[a, order[j]]
                g[a, j] = x
                m = x if x < m else m
            low[a, k] = m
    return g, starts, low


@njit(cache=True, nogil=True)
def lazy_witness_minmax(f: np.ndarray, n_cells: int = WITNESS_CELLS) -> np.ndarray:
    """(n_l, n_l) ``E[a, b] = min_w max(f[a, w], f[b, w])`` for a != b, inf on the diagonal.

    Exact pruning by cells of witnesses (:func:`_witness_cells`): every witness of a cell gives the pair at
    least ``max(low[a, k], low[b, k])``, its lower bound.  Each pair scans the cell of smallest bound
    first, then only the cells whose bound is below the minimum found so far: a skipped cell holds no
    smaller maximum.  The value is the minimum of the same maxima as the scan of every witness (min and max
    of float64 are exact, whatever the order): the same floats.  Witnesses near both landmarks of a pair
    lie in a few cells (about 2 of 32 scanned per pair on D3 windows).

    Args:
        f: (n_l, n_w) float64, C-contiguous: witness w's distance to landmark a minus its nu-distance
            (inf where w does not see a, -inf allowed; never nan).  Rows in maxmin order make the first
            ``n_cells`` landmarks well spread, hence compact cells; any order gives the same result.
        n_cells: number of cells (at most n_l are used).
    """
    n_l, n_w = f.shape
    edges = np.full((n_l, n_l), np.inf)
    if n_l < 2:
        return edges
    k_cells = max(1, min(n_cells, n_l))
    g, starts, low = _witness_cells(f, k_cells)
    bound = np.empty(k_cells)
    for a in range(n_l - 1):
        ga, la = g[a], low[a]
        for b in range(a + 1, n_l):
            gb, lb = g[b], low[b]
            first, least = 0, np.inf
            for k in range(k_cells):
                x, y = la[k], lb[k]
                z = x if x > y else y
                bound[k] = z
                if z < least:
                    first, least = k, z
            best = _minmax_range(ga, gb, starts[first], starts[first + 1], np.inf)
            bound[first] = np.inf
            for k in range(k_cells):
                if bound[k] < best:
                    best = _minmax_range(ga, gb, starts[k], starts[k + 1], best)
            edges[a, b] = edges[b, a] = best
    return edges
