"""Incremental, windowed store of encounter events (pure, no rclpy).

The base station feeds every admitted encounter tag into an
:class:`EventStore` (one event per encounter: the two tags of an encounter,
``(t, i, j)`` and ``(t, j, i)``, are the same event ``(t, min, max)``).
Which tags are admitted, and when every tag up to a sim time has arrived,
are rules of the DDS contract: :mod:`swarm_topo_ros.protocol.tag_admission`
and :mod:`swarm_topo_ros.protocol.lossless_tracker`.

Times are kept as integer nanoseconds (the resolution of a ROS stamp), so
deduplication is exact; they leave the store as seconds in :class:`Events`.
Memory is bounded: :meth:`EventStore.discard_before` drops events no future
window needs, and later tags older than that are counted and ignored.  What
the discarded events said about which agents share a component stays:
:meth:`EventStore.agent_labels` (the discarded events' agent groups are
kept as one label per agent, O(agents) memory).
"""
from __future__ import annotations

from typing import Literal

import numpy as np

from ..events import Events
from ..timebase import ns_to_seconds, seconds_to_ns
from .agent_groups import join_labels, run_labels

__all__ = ["EventStore"]


class EventStore:
    """Deduplicated encounter events, sorted by (t, a, b), with a moving lower horizon.

    Attributes:
        n_added: tags (or events) given to :meth:`add` / :meth:`add_one`.
        n_duplicates: of those, how many repeated an event already stored
            (normally one per encounter: the second tag).
        n_too_old: of those, how many were older than the horizon and ignored.
        horizon: events with t < horizon (s) are gone and are not accepted.
    """

    #: Pending tags merged into the sorted arrays once this many accumulate.
    COMPACT_AT = 50_000

    def __init__(self) -> None:
        self._t = np.zeros(0, dtype=np.int64)  # ns, sorted with _a, _b
        self._a = np.zeros(0, dtype=np.int64)
        self._b = np.zeros(0, dtype=np.int64)
        self._pt: list[int] = []
        self._pa: list[int] = []
        self._pb: list[int] = []
        self._horizon_ns: int | None = None
        self.n_added = 0
        self.n_duplicates = 0
        self.n_too_old = 0
        self._gone_labels = np.zeros(0, dtype=np.int64)  # agent groups of the discarded events

    # ------------------------------------------------------------ ingestion
    def add_one(self, t_ns: int, i: int, j: int) -> None:
        """One tag or event: time ``t_ns`` (ns) and two different agent ids (any order)."""
        self.n_added += 1
        if self._horizon_ns is not None and t_ns < self._horizon_ns:
            self.n_too_old += 1
            return
        if i < j:
            self._pa.append(i)
            self._pb.append(j)
        else:
            self._pa.append(j)
            self._pb.append(i)
        self._pt.append(t_ns)
        if len(self._pt) >= self.COMPACT_AT:
            self._compact()

    def add(self, t_ns, i, j) -> None:
        """Many tags: (n,) times in ns and agent ids (each pair in any order)."""
        t_ns = np.asarray(t_ns, dtype=np.int64).reshape(-1)
        i = np.asarray(i, dtype=np.int64).reshape(-1)
        j = np.asarray(j, dtype=np.int64).reshape(-1)
        if not (t_ns.shape == i.shape == j.shape):
            raise ValueError(f"t, i, j must have one length, got {t_ns.shape}, {i.shape}, {j.shape}")
        if np.any(i == j):
            raise ValueError("an encounter needs two different agents")
        self.n_added += t_ns.size
        if self._horizon_ns is not None:
            old = t_ns < self._horizon_ns
            self.n_too_old += int(old.sum())
            t_ns, i, j = t_ns[~old], i[~old], j[~old]
        self._pt.extend(t_ns.tolist())
        self._pa.extend(np.minimum(i, j).tolist())
        self._pb.extend(np.maximum(i, j).tolist())
        if len(self._pt) >= self.COMPACT_AT:
            self._compact()

    def _compact(self) -> None:
        """Merge the pending tags into the sorted, deduplicated arrays.

        Only the pending tags are sorted; when they all come after the stored ones in (t, a, b) order (tags
        arrive in time order, so nearly always) they are appended, else everything is sorted again."""
        if not self._pt:
            return
        n_new = len(self._pt)
        t = np.asarray(self._pt, dtype=np.int64)
        a = np.asarray(self._pa, dtype=np.int64)
        b = np.asarray(self._pb, dtype=np.int64)
        self._pt, self._pa, self._pb = [], [], []
        n_before = self._t.size
        t_first = t.min()
        if n_before and (t_first < self._t[-1] or (t_first == self._t[-1] and self._key_before_last(t, a, b))):
            t, a, b = np.concatenate([self._t, t]), np.concatenate([self._a, a]), np.concatenate([self._b, b])
            self._t, self._a, self._b = self._unique_sorted(t, a, b)
        else:
            t, a, b = self._unique_sorted(t, a, b)
            if n_before and (t[0], a[0], b[0]) == (self._t[-1], self._a[-1], self._b[-1]):
                t, a, b = t[1:], a[1:], b[1:]  # the one pending tag that can equal a stored one
            self._t, self._a, self._b = (np.concatenate([self._t, t]), np.concatenate([self._a, a]),
                                         np.concatenate([self._b, b]))
        self.n_duplicates += n_before + n_new - self._t.size

    def _key_before_last(self, t: np.ndarray, a: np.ndarray, b: np.ndarray) -> bool:
        """Whether a pending tag at the last stored time sorts before the last stored tag in (a, b)."""
        at = t == self._t[-1]
        la, lb = self._a[-1], self._b[-1]
        return bool(np.any(at & ((a < la) | ((a == la) & (b < lb)))))

    @staticmethod
    def _unique_sorted(t: np.ndarray, a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(t, a, b) sorted by time, then ids, each triple once."""
        order = np.lexsort((b, a, t))
        t, a, b = t[order], a[order], b[order]
        keep = np.ones(t.size, dtype=bool)
        keep[1:] = (t[1:] != t[:-1]) | (a[1:] != a[:-1]) | (b[1:] != b[:-1])
        return t[keep], a[keep], b[keep]

    # -------------------------------------------------------------- queries
    def agent_labels(self, t_end: float) -> np.ndarray:
        """(n_agents,) int64 group label per agent id: agents joined by any event up to ``t_end`` (s), the
        discarded ones included, share one (:func:`~.agent_groups.run_labels`)."""
        return run_labels(self.events(-np.inf, t_end), t_end, self._gone_labels)

    def __len__(self) -> int:
        """Distinct events held (after merging what is pending)."""
        self._compact()
        return int(self._t.size)

    @property
    def horizon(self) -> float:
        """Lower bound of the stored times, s (-inf before any discard)."""
        return -np.inf if self._horizon_ns is None else ns_to_seconds(self._horizon_ns)

    def events(self, t_start: float = -np.inf, t_end: float = np.inf) -> Events:
        """Events with ``t_start <= t <= t_end`` (s), sorted by (t, a, b), deduplicated (a copy)."""
        self._compact()
        lo = self._index(t_start, "left")
        hi = max(self._index(t_end, "right"), lo)
        return Events(t=ns_to_seconds(self._t[lo:hi]).astype(np.float64),
                      a=self._a[lo:hi].copy(), b=self._b[lo:hi].copy())

    def _index(self, t: float, side: Literal["left", "right"]) -> int:
        if np.isnan(t):
            raise ValueError("window bound must not be NaN")
        if np.isinf(t):
            return 0 if t < 0 else int(self._t.size)
        return int(np.searchsorted(self._t, seconds_to_ns(t), side=side))

    def discard_before(self, t: float) -> int:
        """Forget events with time < ``t`` (s) and refuse later ones that old; returns how many went.

        The horizon only moves forward (a smaller ``t`` than before is a no-op).
        """
        if np.isnan(t):
            raise ValueError("horizon must not be NaN")
        if np.isinf(t) and t < 0:
            return 0
        if np.isinf(t):
            raise ValueError("horizon must be finite (dropping every future event is never meant)")
        ns = seconds_to_ns(t)
        if self._horizon_ns is not None and ns <= self._horizon_ns:
            return 0
        self._compact()
        self._horizon_ns = ns
        cut = int(np.searchsorted(self._t, ns, side="left"))
        if cut:
            # what they said about who met whom stays
            self._gone_labels = join_labels(self._a[:cut], self._b[:cut], self._gone_labels)
            self._t, self._a, self._b = self._t[cut:], self._a[cut:], self._b[cut:]
        return cut
