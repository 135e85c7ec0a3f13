"""Persistent homology (dimensions 0 and 1) of a flag complex given by edge values.

The filtration: every vertex at 0, edge ``[a, b]`` at ``E[a, b]`` (only finite
values are inserted: an infinite edge never enters), triangles at the largest
of their edges (flag complex, gudhi ``SimplexTree.expansion(2)``).  No
threshold cut is applied, so a finite bar stays finite.  Coefficients Z/2.
Filtration values are in the unit of ``E`` (s for the event metric).

Which bars are features, with the verdict and confidence of the estimate,
is decided in :mod:`.significance`; :func:`persistent_betti` here is a plain
threshold for tests and pictures.  Infinite dimension-0 bars are
the connected components of the whole complex (components of the event graph
that received a landmark); infinite dimension-1 bars cannot occur because
each component ends as a full simplex.
"""
from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass

import gudhi
import numpy as np

from ..defaults import TOPOLOGY

__all__ = [
    "Barcode",
    "flag_persistence",
    "persistence_threshold",
    "persistent_betti",
    "landmark_components",
    "component_persistence",
    "window_persistence",
    "describe",
]


@dataclass(frozen=True)
class Barcode:
    """Persistence intervals of dimensions 0 and 1.

    Attributes:
        h0: (k0, 2) float64 (birth, death) pairs of dimension 0; death may be inf.
        h1: (k1, 2) float64 (birth, death) pairs of dimension 1.
        filtration_end: largest finite edge value (0 if there is none).
    """

    h0: np.ndarray
    h1: np.ndarray
    filtration_end: float

    def intervals(self, dim: int) -> np.ndarray:
        """(k, 2) intervals of dimension ``dim`` (0 or 1)."""
        if dim == 0:
            return self.h0
        if dim == 1:
            return self.h1
        raise ValueError(f"only dimensions 0 and 1 are computed, got {dim}")

    def lengths(self, dim: int) -> np.ndarray:
        """(k,) bar lengths death - birth of dimension ``dim`` (inf for infinite bars)."""
        iv = self.intervals(dim)
        return iv[:, 1] - iv[:, 0]

    @staticmethod
    def empty() -> Barcode:
        return Barcode(np.zeros((0, 2)), np.zeros((0, 2)), 0.0)


def _as_intervals(x) -> np.ndarray:
    arr = np.asarray(x, dtype=np.float64).reshape(-1, 2)
    if arr.size:
        arr = arr[np.lexsort((arr[:, 0], -(arr[:, 1] - arr[:, 0])))]  # longest first
    return arr


#: Persistence engines: ``ripser`` (Bauer's Ripser, the default: 25-30x
#: faster than gudhi's SimplexTree on 200 landmarks, with identical diagrams:
#: test/topology/test_persistence.py checks them against each other) and
#: ``gudhi`` (SimplexTree + expansion, the reference).
ENGINES = ("ripser", "gudhi")


@functools.lru_cache(maxsize=1)
def _ripser_dense() -> Callable[[np.ndarray], list[np.ndarray]]:
    """Ripser on a dense float32 distance matrix: gudhi's binding (``gudhi._ripser_ext``, gudhi >= 3.10, 15 ms
    at 200 landmarks and no import cost), else ripser.py's (which imports scikit-learn: 1.4 s on the first
    call in a process).  Both run Ripser on the matrix rounded to float32, so the diagrams are the same."""
    try:
        from gudhi._ripser_ext import _full
    except ImportError:  # pragma: no cover - older gudhi
        from ripser import ripser

        return lambda d: ripser(d, distance_matrix=True, maxdim=1, coeff=2)["dgms"]
    return lambda d: [np.asarray(x, dtype=np.float64).reshape(-1, 2) for x in _full(d, 1, np.inf, 2)]


def _ripser_barcode(edges: np.ndarray, end: float) -> Barcode:
    d = edges.astype(np.float32)
    np.fill_diagonal(d, 0.0)  # vertices enter at 0
    dgms = list(_ripser_dense()(d)) + [np.zeros((0, 2))] * 2  # gudhi omits dimensions with no simplex
    h = [dg[dg[:, 1] > dg[:, 0]] for dg in dgms[:2]]
    return Barcode(h0=_as_intervals(h[0]), h1=_as_intervals(h[1]), filtration_end=end)


def flag_persistence(edges: np.ndarray, engine: str = "ripser") -> Barcode:
    """Barcode of the flag complex of an edge-value matrix.

    Args:
        edges: (n_l, n_l) symmetric edge entry values; the diagonal is ignored
            (vertices enter at 0); ``inf`` = the edge never enters.
        engine: ``ripser`` or ``gudhi`` (same diagrams; see :data:`ENGINES`).

    Returns:
        :class:`Barcode`, bars sorted longest first.  Zero-length bars are
        dropped (only death > birth is kept).
    """
    if engine not in ENGINES:
        raise ValueError(f"unknown persistence engine {engine!r} (choose from {', '.join(ENGINES)})")
    edges = np.asarray(edges, dtype=np.float64)
    n = edges.shape[0]
    if n == 0:
        return Barcode.empty()
    if edges.shape != (n, n):
        raise ValueError(f"edges must be square, got {edges.shape}")
    iu, ju = np.triu_indices(n, 1)
    vals = edges[iu, ju]
    keep = np.isfinite(vals)
    if np.any(vals[keep] < 0):
        raise ValueError("edge values must be >= 0")
    end = float(vals[keep].max()) if keep.any() else 0.0
    if engine == "ripser":
        return _ripser_barcode(edges, end)
    st = gudhi.SimplexTree()
    st.insert_batch(np.arange(n, dtype=np.int32).reshape(1, n), np.zeros(n))
    if keep.any():
        st.insert_batch(np.vstack([iu[keep], ju[keep]]).astype(np.int32), vals[keep])
        st.expansion(2)
    # persistence_dim_max=False skips the top dimension: needed for H0 of a
    # complex that is only vertices, and for H1 if no triangle exists.
    st.compute_persistence(homology_coeff_field=2, persistence_dim_max=st.dimension() < 2)
    return Barcode(
        h0=_as_intervals(st.persistence_intervals_in_dimension(0)),
        h1=_as_intervals(st.persistence_intervals_in_dimension(1)),
        filtration_end=end,
    )


def persistence_threshold(barcode: Barcode, fraction: float = TOPOLOGY.min_persistence_fraction) -> float:
    """Minimum length of a persistent finite bar: ``fraction * filtration_end``."""
    return float(fraction) * barcode.filtration_end


def persistent_betti(barcode: Barcode, fraction: float = TOPOLOGY.min_persistence_fraction) -> tuple[int, int]:
    """(b0, b1): infinite bars plus finite bars at least ``fraction * filtration_end`` long.

    A plain threshold on one barcode, for tests and for pictures; the
    estimate's rule (gaps, per component, verdict) is
    :func:`swarm_topo_ros.topology.significance.judge`.
    """
    thr = persistence_threshold(barcode, fraction)
    out = []
    for dim in (0, 1):
        lengths = barcode.lengths(dim)
        out.append(int(np.sum(np.isinf(lengths) | (lengths >= thr) & (lengths > 0))))
    return out[0], out[1]


def landmark_components(edges: np.ndarray) -> tuple[int, np.ndarray]:
    """Connected components of the complex at the end of the filtration.

    Args:
        edges: (n_l, n_l) edge values (``inf`` = the edge never enters).

    Returns:
        (count, (n_l,) int64 component label of each landmark).
    """
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import connected_components

    edges = np.asarray(edges, dtype=np.float64)
    n = edges.shape[0]
    if n == 0:
        return 0, np.zeros(0, dtype=np.int64)
    adj = np.isfinite(edges)
    np.fill_diagonal(adj, False)
    if n == 1 or adj.sum() == n * (n - 1):  # every edge enters: one component (most windows; 1 ms of scipy)
        return 1, np.zeros(n, dtype=np.int64)
    k, lab = connected_components(csr_matrix(adj), directed=False)
    return int(k), lab.astype(np.int64)


def component_persistence(edges: np.ndarray, whole: Barcode | None = None) -> list[Barcode]:
    """One :class:`Barcode` per connected component of the complex (see :func:`landmark_components`).

    Each barcode has exactly one infinite H0 bar and its own ``filtration_end``
    (largest finite edge value inside that component), so a component's bars
    can be judged against its own scale.  ``whole``: the barcode of all of
    ``edges`` if already computed; a complex of one component is returned as it.
    """
    return window_persistence(edges, whole)[1]


def window_persistence(edges: np.ndarray, whole: Barcode | None = None) -> tuple[Barcode, list[Barcode]]:
    """The barcode of the whole complex of ``edges`` and one per connected component (:func:`component_persistence`).

    A complex of several components is computed one component at a time, and its whole barcode is their
    union: the flag complex of edges that never join two components is the disjoint union of the
    components' flag complexes, and the homology of a disjoint union is the direct sum, at every filtration
    value, so the diagrams are the same multiset of (birth, death) values as Ripser's on the whole matrix
    (checked in test/topology/test_persistence.py); sorted as :func:`flag_persistence` sorts them.  The
    components cost less together than the whole: 4.5 against 8.2 ms a matrix (the 9 split complexes of
    D2/D3 estimates every 10 s, 250 agents).
    ``whole``: the barcode of all of ``edges`` if already computed.
    """
    edges = np.asarray(edges, dtype=np.float64)
    k, lab = landmark_components(edges)
    if k <= 1:  # no landmark: no component
        bc = whole if whole is not None else flag_persistence(edges)
        return bc, [bc] * k
    comps = [flag_persistence(edges[np.ix_(lab == c, lab == c)]) for c in range(k)]
    if whole is None:
        whole = Barcode(h0=_as_intervals(np.vstack([bc.h0 for bc in comps])),
                        h1=_as_intervals(np.vstack([bc.h1 for bc in comps])),
                        filtration_end=max(bc.filtration_end for bc in comps))
    return whole, comps


def _plural(k: int, word: str, plural: str) -> str:
    return f"{k} {word if k == 1 else plural}"


def describe(betti: tuple[int, int]) -> str:
    """Plain-words Betti numbers: (1, 1) -> "1 component, 1 hole"."""
    b0, b1 = int(betti[0]), int(betti[1])
    return f"{_plural(b0, 'component', 'components')}, {_plural(b1, 'hole', 'holes')}"
