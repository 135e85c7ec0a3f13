"""Synthetic encounter streams (numpy only) for tests and benchmarks.

These are NOT the project simulator (``swarm_topo_ros.sim``); they are two
tiny kinematic toys that produce :class:`~swarm_topo_ros.events.Events`:

* :func:`circle_stream`: agents at constant speed on circles, half of them
  clockwise (the paper's Fig. 4 example);
* :func:`random_walk_stream`: agents doing a persistent random walk in a
  square box with reflecting walls.

An event is recorded at the onset of a contact: at the first time step where
a pair is closer than ``threshold`` (mm) after having been apart.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from ..events import Events

__all__ = ["onset_events", "circle_stream", "random_walk_stream"]


def onset_events(positions: np.ndarray, dt: float, threshold: float, t0: float = 0.0) -> Events:
    """Contact-onset events of a trajectory array.

    Args:
        positions: (n_steps, n_agents, 2) positions, mm.
        dt: time step, s.
        threshold: encounter distance, mm.
        t0: time of step 0, s.

    Returns:
        Events sorted by time.
    """
    ts, ia, ib = [], [], []
    prev: set[tuple[int, int]] = set()
    for k in range(positions.shape[0]):
        pairs = cKDTree(positions[k]).query_pairs(threshold, output_type="ndarray")
        cur = set(map(tuple, pairs.tolist()))
        new = cur - prev
        if new:
            arr = np.array(sorted(new), dtype=np.int64)
            ts.append(np.full(len(arr), t0 + k * dt))
            ia.append(arr[:, 0])
            ib.append(arr[:, 1])
        prev = cur
    if not ts:
        return Events.empty()
    return Events.from_arrays(np.concatenate(ts), np.concatenate(ia), np.concatenate(ib))


def circle_stream(
    n_agents: int = 16,
    radius: float = 200.0,
    speed: float = 10.0,
    duration: float = 200.0,
    threshold: float = 25.0,
    dt: float = 0.1,
    centres: tuple[tuple[float, float], ...] = ((0.0, 0.0),),
    seed: int = 0,
) -> Events:
    """Agents on circles at constant speed, alternate ones counter-clockwise.

    Args:
        n_agents: agents per circle; ids are consecutive, circle by circle.
        radius: circle radius, mm.
        speed: speed along the circle, mm/s.
        duration: simulated time, s.
        threshold: encounter distance, mm.
        dt: time step, s.
        centres: one (x, y) centre per circle, mm (far apart circles never
            exchange events, so the event graph has one component per circle).
        seed: random initial phases.

    Returns:
        Events of all circles (time-sorted).
    """
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, duration + 0.5 * dt, dt)
    omega = speed / radius
    pos = []
    for cx, cy in centres:
        phase = rng.uniform(0, 2 * np.pi, n_agents)
        sign = np.where(np.arange(n_agents) % 2 == 0, 1.0, -1.0)
        ang = phase[None, :] + sign[None, :] * omega * t[:, None]
        pos.append(np.stack([cx + radius * np.cos(ang), cy + radius * np.sin(ang)], axis=-1))
    return onset_events(np.concatenate(pos, axis=1), dt, threshold)


def random_walk_stream(
    n_agents: int = 150,
    box: float = 800.0,
    speed: float = 15.0,
    segment_length: float = 30.0,
    duration: float = 100.0,
    threshold: float = 25.0,
    dt: float = 0.1,
    seed: int = 0,
) -> Events:
    """Persistent random walk in a [0, box]^2 square with reflecting walls.

    Each agent walks straight at ``speed`` (mm/s) and turns to a uniform new
    heading after exponentially distributed segments of mean
    ``segment_length`` (mm); agents start uniformly in the box.

    Returns:
        Events (time-sorted).
    """
    rng = np.random.default_rng(seed)
    n_steps = int(round(duration / dt)) + 1
    p = rng.uniform(0, box, (n_agents, 2))
    head = rng.uniform(0, 2 * np.pi, n_agents)
    p_turn = 1.0 - np.exp(-speed * dt / segment_length)
    out = np.empty((n_steps, n_agents, 2))
    for k in range(n_steps):
        out[k] = p
        turn = rng.random(n_agents) < p_turn
        head[turn] = rng.uniform(0, 2 * np.pi, int(turn.sum()))
        p = p + speed * dt * np.stack([np.cos(head), np.sin(head)], axis=1)
        for d in range(2):
            low, high = p[:, d] < 0, p[:, d] > box
            p[low, d] = -p[low, d]
            p[high, d] = 2 * box - p[high, d]
            flip = low | high
            if d == 0:
                head[flip] = np.pi - head[flip]
            else:
                head[flip] = -head[flip]
    return onset_events(out, dt, threshold)
