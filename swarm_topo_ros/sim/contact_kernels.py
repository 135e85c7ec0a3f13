"""Compiled loops of encounter detection (numba): the pairs in contact at one step, and the contact onsets.

One step of :class:`~swarm_topo_ros.sim.encounters.EncounterDetector` used to be a ``scipy.spatial.cKDTree``
built and queried for the pairs, and about twenty numpy calls to match them against the pairs seen before:
0.27 ms a step for 250 agents, a third of a closed-loop run's simulation (2.1 s in 800 s of sim time, D3).
Here the pairs come from a uniform grid of cells a little wider than the threshold (an agent's contacts lie
in its own cell or the eight around it; cells hashed into O(m) slots) and the matching is one merge of two
sorted key arrays.  The
numbers are the ones the tree gave: a pair is in contact when ``dx * dx + dy * dy <= threshold ** 2`` in
float64, the tree's own test, every candidate pair is tested, and nothing is fused or reordered (numba
compiles without fast-math, so ``dx * dx + dy * dy`` is two roundings and an add, as in scipy).

Keys are ``i * n + j`` (int64, ``i < j``) of agents ``i``, ``j`` among ``n``.  Positions in mm, times in s.

They keep the GIL (no ``nogil``): each call is microseconds, and the emulator steps the world in a
thread beside rclpy's executor, where a call that releases the GIL waits for it to come back
(measured: the Table II run's stepping took 40 s instead of 24 s with ``nogil=True``).
"""
from __future__ import annotations

import numpy as np
from numba import njit

from ..bucket_order import bucket_order

__all__ = ["contact_keys", "match_onsets"]

#: Cell width as a multiple of the threshold: wider than it by far more than a rounding error, so two
#: points within the threshold of each other never lie two cells apart.
_CELL_MARGIN = 1.0 + 1e-6


@njit(cache=True)
def contact_keys(pos: np.ndarray, threshold: float, n: int) -> np.ndarray:
    """Sorted (k,) int64 keys ``i * n + j`` of the pairs ``i < j`` of ``pos`` (m, 2) mm within ``threshold``
    mm of each other (``dx * dx + dy * dy <= threshold ** 2``).

    Cells are bucketed by a hash of their coordinates into a table of a power of two >= 2 m slots (counting
    sort), so memory stays O(m) however far apart the agents are; a candidate is tested only when its own
    cell is the neighbouring cell being visited, so no pair is found twice."""
    m = pos.shape[0]
    if m < 2:
        return np.zeros(0, dtype=np.int64)
    r2 = threshold * threshold
    inv = 1.0 / (threshold * _CELL_MARGIN)
    x0, y0 = pos[0, 0], pos[0, 1]
    for i in range(1, m):
        x0 = min(x0, pos[i, 0])
        y0 = min(y0, pos[i, 1])
    n_slots = 1
    while n_slots < 2 * m:
        n_slots *= 2
    mask = n_slots - 1
    cx = np.empty(m, dtype=np.int64)
    cy = np.empty(m, dtype=np.int64)
    slot = np.empty(m, dtype=np.int64)
    for i in range(m):
        cx[i] = int((pos[i, 0] - x0) * inv) + 1  # >= 1: a neighbouring cell's coordinate stays >= 0
        cy[i] = int((pos[i, 1] - y0) * inv) + 1
        slot[i] = _cell_slot(cx[i], cy[i], mask)
    start, order = bucket_order(slot, n_slots)
    keys = np.empty(max(16, 4 * m), dtype=np.int64)
    k = 0
    for i in range(m):
        xi, yi = pos[i, 0], pos[i, 1]
        for gx in range(cx[i] - 1, cx[i] + 2):
            for gy in range(cy[i] - 1, cy[i] + 2):
                c = _cell_slot(gx, gy, mask)
                for q in range(start[c], start[c + 1]):
                    j = order[q]
                    if j <= i or cx[j] != gx or cy[j] != gy:
                        continue
                    ddx = xi - pos[j, 0]
                    ddy = yi - pos[j, 1]
                    if ddx * ddx + ddy * ddy <= r2:
                        if k == keys.size:
                            grown = np.empty(2 * keys.size, dtype=np.int64)
                            grown[:k] = keys
                            keys = grown
                        keys[k] = i * n + j
                        k += 1
    out = keys[:k].copy()
    out.sort()
    return out


@njit(cache=True, inline="always")
def _cell_slot(x: int, y: int, mask: int) -> int:
    """Hash-table slot of grid cell (x, y) (both >= 0)."""
    return ((x * 73856093) ^ (y * 19349663)) & mask


@njit(cache=True)
def match_onsets(keys: np.ndarray, t: float, old_keys: np.ndarray, old_last: np.ndarray, t_prev: float,
                 first: bool, rearm: float, tol: float):
    """The onsets among this step's contacts, and the pairs to remember.

    Args:
        keys: (k,) sorted int64 keys of the pairs in contact at ``t`` (s).
        old_keys, old_last: (p,) sorted keys of the pairs remembered and the last time (s) each was in contact.
        t_prev: time of the previous step, s (ignored when ``first``).
        first: no step before this one: no contact is an onset.
        rearm: a contact starting at most ``rearm`` (s, + ``tol``) after the pair's last is not an onset.

    Returns:
        (onset keys (sorted), remembered keys (sorted), their last contact times): the contacts at ``t``,
        and the earlier pairs last in contact within ``rearm`` + ``tol`` of ``t``.
    """
    k, p = keys.size, old_keys.size
    onset = np.empty(k, dtype=np.int64)
    mk = np.empty(k + p, dtype=np.int64)
    ml = np.empty(k + p)
    n_on = n_m = 0
    q = 0
    for i in range(k):
        key = keys[i]
        while q < p and old_keys[q] < key:  # an earlier pair not in contact now: kept while within rearm
            if t - old_last[q] <= rearm + tol:
                mk[n_m], ml[n_m] = old_keys[q], old_last[q]
                n_m += 1
            q += 1
        last = -np.inf
        if q < p and old_keys[q] == key:
            last = old_last[q]
            q += 1
        if not first and not (last >= t_prev - tol) and not (t - last <= rearm + tol):
            onset[n_on] = key
            n_on += 1
        mk[n_m], ml[n_m] = key, t
        n_m += 1
    while q < p:
        if t - old_last[q] <= rearm + tol:
            mk[n_m], ml[n_m] = old_keys[q], old_last[q]
            n_m += 1
        q += 1
    return onset[:n_on].copy(), mk[:n_m].copy(), ml[:n_m].copy()

