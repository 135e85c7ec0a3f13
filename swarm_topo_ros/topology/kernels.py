"""Compiled loops of the estimate (numba): maxmin with its Dijkstra rows (this module); the witness offsets
and the lazy witness edges (:mod:`.witness_kernels`), the event graph (:mod:`.event_graph_kernels`).

These are the O(n_l x graph), O(n_l x n_w) and O(n_l^2 x n_w) loops of the pipeline (the last one pruned
exactly by cells of witnesses: :func:`.witness_kernels.lazy_witness_minmax`).
Written in numpy/scipy they cost 0.12 s and 0.07 s per window at n_E 3000 /
n_l 200 (200 scipy Dijkstra calls with their per-call validation; a
(n_l, n_w) temporary per landmark row); compiled, each is one pass over the
data.  The results are the same numbers: Dijkstra sums the same edge weights
along a shortest path, and the witness loop takes the same max and min of
the same float64 values (the scipy/numpy definitions stay in the tests as the
reference).

``cache=True`` stores the machine code beside this file, or in numba's
user-wide cache when the package directory is read-only, so a new process
loads it instead of compiling (measured: about 8 s to compile all of them, once
per machine; 0.6 s for the first call with the code cached).
All distances are in s.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from .event_graph_kernels import event_graph_csr
from .witness_kernels import lazy_witness_minmax, witness_offsets

__all__ = ["sssp", "maxmin_rows", "warm_up", "heap_pop", "heap_push"]


@njit(cache=True, nogil=True, inline="always")
def _sift_up(hd: np.ndarray, hv: np.ndarray, pos: np.ndarray, i: int) -> None:
    d, v = hd[i], hv[i]
    while i > 0:
        p = (i - 1) // 2
        if hd[p] <= d:
            break
        hd[i], hv[i] = hd[p], hv[p]
        pos[hv[i]] = i
        i = p
    hd[i], hv[i] = d, v
    pos[v] = i


@njit(cache=True, nogil=True, inline="always")
def _sift_down(hd: np.ndarray, hv: np.ndarray, pos: np.ndarray, size: int) -> None:
    i = 0
    d, v = hd[0], hv[0]
    while True:
        c = 2 * i + 1
        if c >= size:
            break
        if c + 1 < size and hd[c + 1] < hd[c]:
            c += 1
        if hd[c] >= d:
            break
        hd[i], hv[i] = hd[c], hv[c]
        pos[hv[i]] = i
        i = c
    hd[i], hv[i] = d, v
    pos[v] = i


@njit(cache=True, nogil=True, inline="always")
def heap_pop(hd: np.ndarray, hv: np.ndarray, pos: np.ndarray, size: int):
    """Take the root of the indexed heap (``hd`` keys, ``hv`` vertices, ``pos`` each vertex's place: -1 never
    queued, -2 settled) of ``size`` entries: returns (key, vertex, new size); the vertex is marked settled."""
    d, u = hd[0], hv[0]
    pos[u] = -2
    size -= 1
    if size > 0:
        hd[0], hv[0] = hd[size], hv[size]
        pos[hv[0]] = 0
        _sift_down(hd, hv, pos, size)
    return d, u, size


@njit(cache=True, nogil=True, inline="always")
def heap_push(hd: np.ndarray, hv: np.ndarray, pos: np.ndarray, size: int, v: int, key: float) -> int:
    """Queue vertex ``v`` with ``key``, or lower its key if queued: returns the new size."""
    i = pos[v]
    if i == -1:
        i = size
        size += 1
    hd[i], hv[i] = key, v
    _sift_up(hd, hv, pos, i)
    return size


@njit(cache=True, nogil=True)
def _sssp_into(indptr: np.ndarray, indices: np.ndarray, data: np.ndarray, src: int, dist: np.ndarray,
               hd: np.ndarray, hv: np.ndarray, pos: np.ndarray) -> None:
    """Dijkstra from vertex ``src`` into ``dist`` (n_v,), which holds inf on entry.

    An indexed binary heap with decrease-key: ``hd``/``hv`` (n_v,) hold the keys and vertices, ``pos``
    (n_v,) each vertex's place in the heap (-1: never queued, -2: settled)."""
    pos[:] = -1
    dist[src] = 0.0
    hd[0], hv[0], pos[src] = 0.0, src, 0
    size = 1
    while size > 0:
        d, u, size = heap_pop(hd, hv, pos, size)
        for k in range(indptr[u], indptr[u + 1]):
            v = indices[k]
            nd = d + data[k]
            if nd < dist[v]:
                dist[v] = nd
                size = heap_push(hd, hv, pos, size, v, nd)


@njit(cache=True, nogil=True)
def _sssp_buckets(indptr: np.ndarray, indices: np.ndarray, data: np.ndarray, src: int, dist: np.ndarray,
                  settled: np.ndarray, head: np.ndarray, ent_v: np.ndarray, ent_next: np.ndarray,
                  inv_width: float) -> None:
    """Dijkstra from ``src`` into ``dist`` (inf on entry) with a circular bucket queue (Dinitz 1978).

    Buckets are half the smallest edge weight wide, so a vertex taken from the lowest non-empty bucket
    has its final distance (every relaxation from that bucket lands at least one bucket higher, float
    rounding included) and the buckets need no order inside.  ``head`` holds a power of two > max weight /
    width + 2 of slots (tentative distances span at most the largest weight), ``ent_v``/``ent_next`` at least
    nnz + 1 entries (one per successful relaxation).  Each vertex's distance is the minimum over its
    neighbours of their distance plus the weight, as in the heap version: the same floats."""
    mask = head.size - 1  # a power of two: slot = bucket & mask
    settled[:] = False
    head[:] = -1
    dist[src] = 0.0
    ent_v[0], ent_next[0], head[0] = src, -1, 0
    n_ent, pending, cur = 1, 1, 0
    while pending > 0:
        slot = cur & mask
        e = head[slot]
        head[slot] = -1
        while e != -1:
            v = ent_v[e]
            e = ent_next[e]
            pending -= 1
            if settled[v]:
                continue  # a stale entry: v was settled from a lower bucket
            settled[v] = True
            dv = dist[v]
            for k in range(indptr[v], indptr[v + 1]):
                u = indices[k]
                nd = dv + data[k]
                if nd < dist[u]:
                    dist[u] = nd
                    b = int(nd * inv_width) & mask
                    ent_v[n_ent], ent_next[n_ent], head[b] = u, head[b], n_ent
                    n_ent += 1
                    pending += 1
        cur += 1


#: Bucket slots allowed per graph vertex before the heap is used instead: the bucket queue walks
#: (largest distance / bucket width) slots per source, cheap when times lie on a step grid (the
#: simulator's 0.1 s), not when two events of an agent can be nanoseconds apart.
_SLOTS_PER_VERTEX = 4


@njit(cache=True, nogil=True)
def _workspace(indptr: np.ndarray, indices: np.ndarray, data: np.ndarray):
    """Buffers of :func:`_search` on this graph, and which queue it uses: the bucket queue (``head`` has
    slots) when the weights allow few enough buckets, else the heap (``hd``/``hv``/``pos`` have n_v)."""
    n = indptr.size - 1
    w_min = data.min() if data.size else 1.0
    w_max = data.max() if data.size else 1.0
    inv_width = 2.0 / w_min
    n_slots = 1 << int(np.ceil(np.log2(int(w_max * inv_width) + 3)))
    if n_slots > _SLOTS_PER_VERTEX * n + 1024:
        n_slots = 0
    n_ent = indices.size + 1 if n_slots else 0
    n_heap = 0 if n_slots else n
    return (inv_width, np.empty(n_slots, dtype=np.int64), np.empty(n_ent, dtype=np.int64),
            np.empty(n_ent, dtype=np.int64), np.empty(n, dtype=np.bool_), np.empty(n_heap),
            np.empty(n_heap, dtype=np.int64), np.empty(n_heap, dtype=np.int64))


@njit(cache=True, nogil=True)
def _search(indptr: np.ndarray, indices: np.ndarray, data: np.ndarray, src: int, dist: np.ndarray, ws) -> None:
    """Dijkstra from ``src`` into ``dist`` (inf on entry) with the queue :func:`_workspace` chose."""
    inv_width, head, ent_v, ent_next, settled, hd, hv, pos = ws
    if head.size:
        _sssp_buckets(indptr, indices, data, src, dist, settled, head, ent_v, ent_next, inv_width)
    else:
        _sssp_into(indptr, indices, data, src, dist, hd, hv, pos)


@njit(cache=True, nogil=True)
def sssp(indptr: np.ndarray, indices: np.ndarray, data: np.ndarray, src: int) -> np.ndarray:
    """(n_v,) shortest-path distances from vertex ``src`` of the CSR graph (weights > 0), inf where unreachable
    (the queue :func:`maxmin_rows` would use on this graph)."""
    dist = np.full(indptr.size - 1, np.inf)
    _search(indptr, indices, data, src, dist, _workspace(indptr, indices, data))
    return dist


@njit(cache=True, nogil=True)
def maxmin_rows(indptr: np.ndarray, indices: np.ndarray, data: np.ndarray, cand_v: np.ndarray, first: int,
                n_landmarks: int):
    """Maxmin selection among candidates, with each landmark's distances to every candidate.

    Args:
        indptr, indices, data: the CSR arrays of the graph (weights > 0, s).
        cand_v: (m,) int64 graph vertex of each candidate.
        first: position (in ``cand_v``) of the first landmark.
        n_landmarks: wanted count; selection stops early once every candidate is at 0 from a landmark.

    Returns:
        (index (k,) int64 positions in selection order, rows (k, m) float64 distances,
        mind (m,) distance of each candidate to its nearest landmark, radius (k,) pick radii (inf first)).
    """
    m = cand_v.size
    index = np.empty(n_landmarks, dtype=np.int64)
    radius = np.empty(n_landmarks)
    rows = np.empty((n_landmarks, m))
    mind = np.full(m, np.inf)
    dist = np.empty(indptr.size - 1)
    ws = _workspace(indptr, indices, data)
    index[0], radius[0] = first, np.inf
    k = 0
    while True:
        dist[:] = np.inf
        _search(indptr, indices, data, cand_v[index[k]], dist, ws)
        for j in range(m):
            x = dist[cand_v[j]]
            rows[k, j] = x
            if x < mind[j]:
                mind[j] = x
        k += 1
        if k >= n_landmarks:
            break
        nxt = 0  # argmax, first maximum as numpy's
        for j in range(1, m):
            if mind[j] > mind[nxt]:
                nxt = j
        if mind[nxt] <= 0.0:
            break  # every candidate coincides with a landmark
        index[k], radius[k] = nxt, mind[nxt]
    return index[:k].copy(), rows[:k].copy(), mind, radius[:k].copy()


def warm_up() -> None:
    """Load (or compile) every kernel on a two-vertex graph: a process pays numba's first-call cost
    (about 0.6 s with the machine code cached, 8 s without) here, at start-up, not in its first barcode."""
    # the argument types build_event_graph passes (numba compiles one version per argument signature)
    event_graph_csr(np.array([0, 0]), np.array([1, 1]), np.array([0.0, 1.0]), 0.0, 1)
    indptr, indices, data = np.array([0, 1, 2], np.int32), np.array([1, 0], np.int32), np.array([1.0, 1.0])
    sssp(indptr, indices, data, 0)
    maxmin_rows(indptr, indices, data, np.array([0, 1], np.int64), 0, 2)
    witness_offsets(np.zeros((2, 2)), 2)
    lazy_witness_minmax(np.zeros((2, 2)))
