"""Compiled loops of one motion-model step (numba): the time budget, the wall walk, leaving the wall, the legs
of the random walk and where they end, and the wall positions.

:class:`~swarm_topo_ros.sim.motion.Swarm` was about a hundred numpy calls a step on arrays of a few hundred
agents, so a step cost its call overheads: 0.45 ms for 250 agents, a quarter of a closed-loop run's wall
time.  The arithmetic moved here unchanged: every value is the same float64 operations in the same order
(numba compiles without fast-math), so a seed gives the same trajectories and encounters, bit for bit.
Random draws stay in numpy, between these calls, in their order: numba accepts a ``numpy.random.Generator``
but unboxes it in about 12 us a call, longer than the draws.  ``shapely.contains_xy`` (is a leg's end inside
the walkable region) also stays outside.  Lengths in mm, times in s, angles in rad.

They keep the GIL (no ``nogil``): each call is microseconds, and the emulator steps the world in a
thread beside rclpy's executor, where a call that releases the GIL waits for it to come back
(measured: the Table II run's stepping took 40 s instead of 24 s with ``nogil=True``).
"""
from __future__ import annotations

import numpy as np
from numba import njit

from swarm_topo_ros.sim import track_kernels

__all__ = ["plan_step", "wall_move", "wall_exit", "walk_legs", "after_leg", "leg_ends", "land", "refresh"]


@njit(cache=True)
def plan_step(stop_left: np.ndarray, until_stop: np.ndarray, zone: np.ndarray, dt: float, zone_p: int):
    """This step's time budget of each of the N agents: first finish stops, then move, maybe stop again.

    Updates ``stop_left`` and ``until_stop`` (N,) s in place.  Returns (budget (N,) s left after the stop,
    move_time (N,) s of motion, will_stop (int64 agents whose next stop starts this step), wall and walk
    (int64 moving agents on the wall (``zone == zone_p``) and in the central zone))."""
    n = stop_left.size
    budget = np.empty(n)
    move_time = np.empty(n)
    stops = np.empty(n, dtype=np.int64)
    wall = np.empty(n, dtype=np.int64)
    walk = np.empty(n, dtype=np.int64)
    n_stop = n_wall = n_walk = 0
    for i in range(n):
        b = dt
        used = stop_left[i] if stop_left[i] < b else b
        stop_left[i] -= used
        b -= used
        budget[i] = b
        moving = b > 0
        will_stop = moving and until_stop[i] <= b
        mt = until_stop[i] if will_stop else b
        if not moving:
            mt = 0.0
        move_time[i] = mt
        if moving and not will_stop:
            until_stop[i] = until_stop[i] - mt
        if will_stop:
            stops[n_stop] = i
            n_stop += 1
        if moving:
            if zone[i] == zone_p:
                wall[n_wall] = i
                n_wall += 1
            else:
                walk[n_walk] = i
                n_walk += 1
    return budget, move_time, stops[:n_stop].copy(), wall[:n_wall].copy(), walk[:n_walk].copy()


@njit(cache=True)
def wall_move(idx: np.ndarray, tmove: np.ndarray, speed: float, speed_factor: np.ndarray, exit_left: np.ndarray,
              s: np.ndarray, wdir: np.ndarray) -> np.ndarray:
    """Wall followers ``idx`` walk ``tmove`` (k,) s along the track, at most until their exit time: updates
    ``s`` (mm) and ``exit_left`` (s) in place; returns the agents (int64) whose exit time came."""
    leave = np.empty(idx.size, dtype=np.int64)
    n_leave = 0
    for t in range(idx.size):
        a = idx[t]
        v = speed * speed_factor[a]
        t_wall = tmove[t] if tmove[t] < exit_left[a] else exit_left[a]
        s[a] += wdir[a] * v * t_wall
        exit_left[a] -= t_wall
        if exit_left[a] <= 0.0:
            leave[n_leave] = a
            n_leave += 1
    return leave[:n_leave].copy()


@njit(cache=True)
def wall_exit(leave: np.ndarray, theta: np.ndarray, track, ring: np.ndarray, s: np.ndarray, pos: np.ndarray,
              heading: np.ndarray, zone: np.ndarray, exit_left: np.ndarray, exited: np.ndarray,
              exit_angle: np.ndarray, zone_c: int) -> None:
    """Agents ``leave`` step off the wall at angles ``theta`` (k,) from its tangent (clipped into the open
    interval (0, pi): exactly 0 would walk along the wall), into the region on its left.  ``track``: the
    track's :attr:`~swarm_topo_ros.sim.track.Track.arrays`."""
    at, tan = track_kernels.locate(track, ring[leave], s[leave])
    lo, hi = 1e-6, np.pi - 1e-6
    for t in range(leave.size):
        a = leave[t]
        th = theta[t] if theta[t] > lo else lo
        th = th if th < hi else hi
        pos[a, 0] = at[t, 0]
        pos[a, 1] = at[t, 1]
        heading[a] = np.arctan2(tan[t, 1], tan[t, 0]) + th
        zone[a] = zone_c
        exit_left[a] = np.inf
        exited[a] = True
        exit_angle[a] = th


@njit(cache=True)
def walk_legs(idx: np.ndarray, tmove: np.ndarray, speed: float, speed_factor: np.ndarray, seg_left: np.ndarray):
    """Random walkers ``idx``: the distance (k,) mm each walks in ``tmove`` (k,) s, and its first leg (k,) mm,
    to the end of its segment or of the step."""
    dist = np.empty(idx.size)
    leg1 = np.empty(idx.size)
    for t in range(idx.size):
        d = speed * speed_factor[idx[t]] * tmove[t]
        dist[t] = d
        leg1[t] = d if d < seg_left[idx[t]] else seg_left[idx[t]]
    return dist, leg1


@njit(cache=True)
def after_leg(idx: np.ndarray, leg: np.ndarray, caught: np.ndarray, seg_left: np.ndarray) -> np.ndarray:
    """Shorten the segments of ``idx`` by their legs (mm); returns the (k,) bool mask of the walkers whose
    segment ended there and who were not caught by the wall: they turn."""
    turn = np.zeros(idx.size, dtype=np.bool_)
    for t in range(idx.size):
        seg_left[idx[t]] -= leg[t]
        turn[t] = not caught[t] and seg_left[idx[t]] <= 0.0
    return turn


@njit(cache=True)
def leg_ends(pos: np.ndarray, heading: np.ndarray, idx: np.ndarray, length: np.ndarray):
    """Start (k, 2) and end (k, 2) mm of a straight leg of ``length`` (k,) mm of each agent ``idx``."""
    k = idx.size
    p0 = np.empty((k, 2))
    p1 = np.empty((k, 2))
    for t in range(k):
        a = idx[t]
        p0[t, 0], p0[t, 1] = pos[a, 0], pos[a, 1]
        p1[t, 0] = pos[a, 0] + length[t] * np.cos(heading[a])
        p1[t, 1] = pos[a, 1] + length[t] * np.sin(heading[a])
    return p0, p1


@njit(cache=True)
def land(idx: np.ndarray, p0: np.ndarray, p1: np.ndarray, out: np.ndarray, track, eps_u: float, pos: np.ndarray,
         heading: np.ndarray, zone: np.ndarray, ring: np.ndarray, s: np.ndarray, zone_p: int):
    """End the legs of ``idx``: an agent whose leg ends inside the region (``out`` False) is at its end; one
    whose leg ends outside was caught by the wall where the leg first crosses the track (or, if no crossing
    is found, e.g. exactly through a vertex, at the track point nearest its end) and walks it in the
    direction of its heading.

    Returns (the caught agents (int64), the sign of their heading along the track (+1, -1, or 0 when
    perpendicular: the caller draws it)).  ``track``: the track's :attr:`~swarm_topo_ros.sim.track.Track.arrays`."""
    ring_offset, _, gstart, seg_ring, start, vec, length, s0 = track
    out_at = np.flatnonzero(out)
    hit, seg, along = track_kernels.first_hit(p0[out_at], p1[out_at], start, vec, length, s0, eps_u)
    miss = np.flatnonzero(~hit)
    if miss.size:
        r, s_m = track_kernels.nearest(p1[out_at[miss]], start, vec, length, seg_ring, s0)
        for t in range(miss.size):
            seg[miss[t]] = np.searchsorted(gstart, ring_offset[r[t]] + s_m[t], side="right") - 1
            along[miss[t]] = s_m[t]
    for t in range(idx.size):
        if not out[t]:
            pos[idx[t], 0], pos[idx[t], 1] = p1[t, 0], p1[t, 1]
    caught = idx[out_at]
    sign = np.empty(caught.size)
    for t in range(caught.size):
        a, j = caught[t], seg[t]
        zone[a] = zone_p
        ring[a] = seg_ring[j]
        s[a] = along[t]
        dot = np.cos(heading[a]) * vec[j, 0] + np.sin(heading[a]) * vec[j, 1]
        sign[t] = 1.0 if dot > 0.0 else (-1.0 if dot < 0.0 else 0.0)
    return caught, sign


@njit(cache=True)
def refresh(zone: np.ndarray, zone_p: int, ring: np.ndarray, s: np.ndarray, pos: np.ndarray, track) -> None:
    """Positions (mm) of the agents on the wall from their track coordinates (``track``: the track's
    :attr:`~swarm_topo_ros.sim.track.Track.arrays`)."""
    on = np.flatnonzero(zone == zone_p)
    if on.size:
        at, _ = track_kernels.locate(track, ring[on], s[on])
        for t in range(on.size):
            pos[on[t], 0], pos[on[t], 1] = at[t, 0], at[t, 1]
