"""A tau_exit switch queued between two steps of the world (pure).

A biobot's new ``tau_exit`` (s; inf = WF, 0 = RW) is visible at once (its
parameter reads it back), but its exit-time draw is taken before the next
step, for all agents of the switch in agent order, one draw call per value
(as ``Swarm.set_tau_exit(slice(None), v)`` does in the closed loop), not in
the order the parameter requests arrived: a seed gives the same run whatever
DDS did.  A request that changes nothing (a re-sent request, or the first
phase's tau_exit) draws nothing.
"""
from __future__ import annotations

import numpy as np

__all__ = ["TauExitQueue"]


class TauExitQueue:
    """Pending tau_exit values by agent index."""

    def __init__(self) -> None:
        self._pending: dict[int, float] = {}

    def __bool__(self) -> bool:
        return bool(self._pending)

    def __len__(self) -> int:
        return len(self._pending)

    def request(self, index: int, value: float, current: float) -> bool:
        """Agent ``index`` is to take ``value`` (s); ``current``: its tau_exit now (s).  True if queued
        (the caller then shows the new value at once)."""
        value = float(value)
        if index not in self._pending and current == value:
            return False
        self._pending[int(index)] = value
        return True

    def drain(self) -> list[tuple[np.ndarray, float]]:
        """The queued switches as ``(agent indices, shape (k,) int, sorted; value s)`` groups, in the
        order of each value's first agent; the queue is empty afterwards."""
        pending, self._pending = self._pending, {}
        if not pending:
            return []
        agents = np.array(sorted(pending), dtype=np.int64)
        values = np.array([pending[i] for i in agents.tolist()])
        return [(agents[values == v], v) for v in dict.fromkeys(values.tolist())]
