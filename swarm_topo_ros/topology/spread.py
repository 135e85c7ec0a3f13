"""Is the swarm evenly spread over what it explores?  The index of dispersion of its agents' encounter counts (pure).

An agent's encounters in a span of time are roughly a Poisson count whose rate is the local agent density
times its speed and the contact cross-section; over a swarm spread evenly the counts differ by that noise
and by the agents' own speeds and stops, so their variance is a small multiple of their mean.  Where the
density varies (a swarm started in a cluster, hundreds of seconds later still two or three times denser on
one side of the arena), agents of the sparse side meet fewer others and the variance grows with the square
of the density contrast.  The variance over the mean is Fisher's index of dispersion of the counts (the
statistic of his test of a Poisson sample).  Encounter events only: no position is used.

Measured with this function on tuning arenas (generator 600-659, 1-3 rooms, 0-3 holes of at least 250 mm,
the paper's density; docs/accuracy.md "Session 22"), over the last 30 s of a random walk: 1.9-2.6 from a
uniform start and 2.6-10.8 after a clustered start and 150 s of wall following (10th-90th percentiles),
where arena 621's density per ninth of the arena ranged from 0.27 to 1.48 of its mean and the holes of the
sparse part were missed.
"""
from __future__ import annotations

import numpy as np

from ..events import Events

__all__ = ["encounter_dispersion"]


def encounter_dispersion(events: Events, t0: float, t1: float) -> float:
    """Variance over mean of the encounter counts of the agents seen in ``[t0, t1]`` (s).

    Each event counts once for each of its two agents; agents with no event in the span are not seen (the
    base station knows no roster) and do not count.  nan with fewer than two agents seen.
    """
    win = events.in_window(t0, t1)
    if len(win) == 0:
        return float("nan")
    _, counts = np.unique(np.concatenate([win.a, win.b]), return_counts=True)
    if counts.size < 2:
        return float("nan")
    return float(counts.var() / counts.mean())
