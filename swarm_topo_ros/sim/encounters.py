"""Encounter detection: contact onsets between agents closer than T_e.

Semantics (configurable through :class:`swarm_topo_ros.defaults.EncounterParams`):

- a pair is *in contact* at a step when its distance is at most ``threshold`` (mm);
- an encounter event is recorded at the first step of a contact (its onset),
  so a pair in continuous contact is one event, however long it lasts;
- a contact that starts less than ``rearm`` seconds after the pair's previous
  contact ended is the same encounter (no new event);
- pairs already in contact at the first update are not onsets (they did not
  *come* within the threshold).

The pairs come from a uniform grid of cells (no O(N^2) distance matrix) and
the state kept is the set of pairs seen in contact within the last ``rearm``
seconds, as sorted int64 keys ``i * N + j``; both loops are compiled
(:mod:`.contact_kernels`).  A pair is in contact when ``dx^2 + dy^2 <=
threshold^2`` in float64 (the test of ``scipy.spatial.cKDTree.query_pairs``,
which this replaced: the same pairs, bit for bit).
"""
from __future__ import annotations

import numpy as np

from swarm_topo_ros.defaults import ENCOUNTER, EncounterParams
from swarm_topo_ros.sim.contact_kernels import contact_keys, match_onsets
from swarm_topo_ros.timebase import TIME_TOL


class EncounterDetector:
    """Finds contact onsets among N agents, step by step."""

    def __init__(self, n_agents: int, params: EncounterParams = ENCOUNTER):
        if params.threshold <= 0:
            raise ValueError(f"encounter threshold must be > 0 mm, got {params.threshold}")
        if params.rearm < 0:
            raise ValueError(f"re-arm time must be >= 0 s, got {params.rearm}")
        self.n = int(n_agents)
        self.params = params
        self._keys = np.zeros(0, dtype=np.int64)  # sorted: pairs seen recently
        self._last = np.zeros(0)  # (len(_keys),) last time each was in contact, s
        self._t_prev: float | None = None

    def contacts(self, positions: np.ndarray) -> np.ndarray:
        """(k, 2) int64 pairs ``i < j`` within the threshold, sorted; positions (N, 2) mm."""
        keys = self._contact_keys(positions)
        return np.column_stack([keys // self.n, keys % self.n])

    def _contact_keys(self, positions: np.ndarray) -> np.ndarray:
        pos = np.ascontiguousarray(positions, dtype=np.float64)
        if pos.shape != (self.n, 2):
            raise ValueError(f"positions must be ({self.n}, 2) mm, got {pos.shape}")
        return contact_keys(pos, float(self.params.threshold), self.n)

    def update(self, t: float, positions: np.ndarray) -> np.ndarray:
        """Pairs whose contact starts at time ``t`` (s): (k, 2) int64, ``i < j``, sorted."""
        keys = self._contact_keys(positions)
        t_prev = self._t_prev
        new, self._keys, self._last = match_onsets(keys, float(t), self._keys, self._last,
                                                   0.0 if t_prev is None else float(t_prev), t_prev is None,
                                                   float(self.params.rearm), TIME_TOL)
        self._t_prev = t
        return np.column_stack([new // self.n, new % self.n])


def tags_by_observer(pairs: np.ndarray) -> dict[int, list[int]]:
    """The encounter tags of one step's contact onsets, by the biobot that reports them.

    Every encounter is two-sided: onset ``(i, j)`` (``pairs`` shape (k, 2), int) is reported by ``i`` as
    ``i -> j`` and by ``j`` as ``j -> i`` (the base station admits an encounter only when both came).
    Returns observer -> the agents it met, in onset order.
    """
    met: dict[int, list[int]] = {}
    for i, j in np.asarray(pairs, dtype=np.int64).reshape(-1, 2).tolist():
        met.setdefault(i, []).append(j)
        met.setdefault(j, []).append(i)
    return met
