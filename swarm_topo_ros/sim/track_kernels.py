"""Compiled loops of the wall-following track (numba): points at an arclength, a leg's first crossing, the
nearest track point.

They were numpy expressions over (k,) agents or (k, M) agent-segment pairs, a dozen calls each, made up to
four times in every step of the motion model; compiled, each is one pass.  Every value is computed by the
same float64 operations in the same order as the numpy expressions they replace (numba compiles without
fast-math: nothing is fused or reassociated), so the positions are the same bit for bit; ``test/sim``
compares them with numpy definitions kept there.  Lengths in mm.

They keep the GIL (no ``nogil``): each call is microseconds, and the emulator steps the world in a
thread beside rclpy's executor, where a call that releases the GIL waits for it to come back
(measured: the Table II run's stepping took 40 s instead of 24 s with ``nogil=True``).
"""
from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["locate", "first_hit", "nearest"]


@njit(cache=True)
def locate(arrays, ring: np.ndarray, s: np.ndarray):
    """Points at arclength ``s`` (k,) mm on rings ``ring`` (k,): positions (k, 2) and unit tangents (k, 2).

    ``arrays``: the track's (ring_offset, ring_length, gstart, ring, start, vec, length, s0) as in
    :class:`~swarm_topo_ros.sim.track.Track` (:attr:`~swarm_topo_ros.sim.track.Track.arrays`); ``s`` is wrapped
    modulo the ring's perimeter (``np.mod``: the divisor's sign), and a point wrapped past a ring's last segment
    belongs to it.
    """
    ring_offset, ring_length, gstart, seg_ring, start, vec, length, _ = arrays
    k = ring.size
    pos = np.empty((k, 2))
    tan = np.empty((k, 2))
    last = gstart.size - 1
    for i in range(k):
        r = ring[i]
        g = ring_offset[r] + np.mod(s[i], ring_length[r])
        j = np.searchsorted(gstart, g, side="right") - 1
        j = 0 if j < 0 else (last if j > last else j)
        if seg_ring[j] != r:
            j = np.searchsorted(seg_ring, r, side="right") - 1
        tx = vec[j, 0] / length[j]
        ty = vec[j, 1] / length[j]
        a = g - gstart[j]
        a = a if a > 0.0 else 0.0
        a = a if a < length[j] else length[j]
        pos[i, 0] = start[j, 0] + tx * a
        pos[i, 1] = start[j, 1] + ty * a
        tan[i, 0] = tx
        tan[i, 1] = ty
    return pos, tan


@njit(cache=True)
def first_hit(p0: np.ndarray, p1: np.ndarray, start: np.ndarray, vec: np.ndarray, length: np.ndarray,
              s0: np.ndarray, eps_u: float):
    """First crossing of each leg ``p0`` -> ``p1`` (k, 2) mm with the track's segments (``start``, ``vec``
    (M, 2)): ``(hit, seg, along)`` as :meth:`~swarm_topo_ros.sim.track.Track.first_hit` defines them.

    Crossings at a fraction ``u <= eps_u`` of the leg are ignored (an agent leaving the wall starts on it);
    on equal fractions the first segment wins."""
    k = p0.shape[0]
    m = start.shape[0]
    hit = np.zeros(k, dtype=np.bool_)
    seg = np.full(k, -1, dtype=np.int64)
    along = np.zeros(k)
    for i in range(k):
        rx = p1[i, 0] - p0[i, 0]
        ry = p1[i, 1] - p0[i, 1]
        best, bj, bv = np.inf, 0, 0.0
        for j in range(m):
            sx, sy = vec[j, 0], vec[j, 1]
            denom = rx * sy - ry * sx
            if denom == 0.0:
                continue
            qx = start[j, 0] - p0[i, 0]
            qy = start[j, 1] - p0[i, 1]
            u = (qx * sy - qy * sx) / denom
            v = (qx * ry - qy * rx) / denom
            if u > eps_u and u <= 1.0 and v >= 0.0 and v <= 1.0 and u < best:
                best, bj, bv = u, j, v
        if best < np.inf:
            hit[i] = True
            seg[i] = bj
            along[i] = s0[bj] + bv * length[bj]
        else:
            along[i] = s0[0] + 0.0 * length[0]
    return hit, seg, along


@njit(cache=True)
def nearest(pos: np.ndarray, start: np.ndarray, vec: np.ndarray, length: np.ndarray, seg_ring: np.ndarray,
            s0: np.ndarray):
    """Nearest track point of each of ``pos`` (k, 2) mm: (ring (k,), arclength on it (k,) mm); on equal
    distances the first segment wins."""
    k = pos.shape[0]
    m = start.shape[0]
    ring = np.empty(k, dtype=np.int64)
    s = np.empty(k)
    for i in range(k):
        best, bj, bu = np.inf, 0, 0.0
        for j in range(m):
            dx = pos[i, 0] - start[j, 0]
            dy = pos[i, 1] - start[j, 1]
            u = (dx * vec[j, 0] + dy * vec[j, 1]) / (length[j] * length[j])
            u = u if u > 0.0 else 0.0
            u = u if u < 1.0 else 1.0
            d = np.hypot(pos[i, 0] - (start[j, 0] + u * vec[j, 0]), pos[i, 1] - (start[j, 1] + u * vec[j, 1]))
            if d < best:
                best, bj, bu = d, j, u
        ring[i] = seg_ring[bj]
        s[i] = s0[bj] + bu * length[bj]
    return ring, s
