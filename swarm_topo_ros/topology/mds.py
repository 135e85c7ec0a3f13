"""Classical (Torgerson) multidimensional scaling, for pictures only.

The event metric has ``inf`` between connected components, which classical
MDS cannot embed.  :func:`classical_mds` therefore embeds each finite
component separately and places the components side by side along x, each
shifted right of the previous one by a gap of half the largest component
extent (drawing only: the offsets carry no metric meaning).
"""
from __future__ import annotations

import numpy as np
from scipy.linalg import eigh
from scipy.sparse.csgraph import connected_components

__all__ = ["classical_mds", "classical_mds_connected", "finite_components"]


def finite_components(dist: np.ndarray) -> tuple[int, np.ndarray]:
    """Components of the graph "finite distance": (count, (n,) labels)."""
    dist = np.asarray(dist, dtype=np.float64)
    n = dist.shape[0]
    if n == 0:
        return 0, np.zeros(0, dtype=np.int64)
    k, lab = connected_components(np.isfinite(dist).astype(np.int8), directed=False)
    return int(k), lab.astype(np.int64)


def classical_mds_connected(dist: np.ndarray, dim: int = 2) -> np.ndarray:
    """Classical MDS of an all-finite (n, n) distance matrix.

    Args:
        dist: (n, n) symmetric finite distances (any unit, e.g. s).
        dim: embedding dimension.

    Returns:
        (n, dim) coordinates in the unit of ``dist``; columns for negative or
        missing eigenvalues are zero.
    """
    d = np.asarray(dist, dtype=np.float64)
    n = d.shape[0]
    out = np.zeros((n, dim))
    if n < 2:
        return out
    if not np.all(np.isfinite(d)):
        raise ValueError("classical_mds_connected needs finite distances; use classical_mds")
    d2 = (0.5 * (d + d.T)) ** 2
    b = -0.5 * (d2 - d2.mean(axis=0)[None, :] - d2.mean(axis=1)[:, None] + d2.mean())
    k = min(dim, n)
    w, v = eigh(b, subset_by_index=[n - k, n - 1])
    w, v = w[::-1], v[:, ::-1]
    pos = w > 0
    out[:, :k][:, pos] = v[:, pos] * np.sqrt(w[pos])[None, :]
    return out


def classical_mds(dist: np.ndarray, dim: int = 2) -> np.ndarray:
    """Classical MDS with ``inf`` handled per finite component (see module docstring).

    Args:
        dist: (n, n) symmetric distances, ``inf`` between components.
        dim: embedding dimension (>= 1).

    Returns:
        (n, dim) coordinates.
    """
    d = np.asarray(dist, dtype=np.float64)
    n = d.shape[0]
    out = np.zeros((n, dim))
    k, lab = finite_components(d)
    if k <= 1:
        return classical_mds_connected(d, dim) if n else out
    parts = []
    for c in range(k):
        idx = np.flatnonzero(lab == c)
        parts.append((idx, classical_mds_connected(d[np.ix_(idx, idx)], dim)))
    extent = max(float(np.ptp(p[:, 0])) if len(p) > 1 else 0.0 for _, p in parts)
    gap = 0.5 * extent if extent > 0 else 1.0
    x = 0.0
    for idx, p in parts:
        p = p - p.mean(axis=0)
        p[:, 0] += x - p[:, 0].min()
        out[idx] = p
        x = float(p[:, 0].max()) + gap
    return out
