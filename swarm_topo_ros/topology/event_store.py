"""Incremental, windowed store of encounter events and the lossless accounting (pure, no rclpy).

The base station feeds every encounter tag into an :class:`EventStore` (one
event per encounter: the two tags of an encounter, ``(t, i, j)`` and
``(t, j, i)``, are the same event ``(t, min, max)``) and into a
:class:`LosslessTracker`, which tells when every tag up to a sim time has
arrived (the synchronisation protocol of ``docs/ros_graph.md``).

Times are kept as integer nanoseconds (the resolution of a ROS stamp), so
deduplication is exact; they leave the store as seconds in :class:`Events`.
Memory is bounded: :meth:`EventStore.discard_before` drops events no future
window needs, and later tags older than that are counted and ignored.
"""
from __future__ import annotations

from collections import deque
from typing import Literal

import numpy as np

from ..events import Events
from ..timebase import ns_to_seconds, seconds_to_ns

__all__ = ["EventStore", "LosslessTracker"]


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
        if not self._pt:
            return
        n_new = len(self._pt)
        t = np.concatenate([self._t, np.asarray(self._pt, dtype=np.int64)])
        a = np.concatenate([self._a, np.asarray(self._pa, dtype=np.int64)])
        b = np.concatenate([self._b, np.asarray(self._pb, dtype=np.int64)])
        self._pt, self._pa, self._pb = [], [], []
        order = np.lexsort((b, a, t))
        t, a, b = t[order], a[order], b[order]
        keep = np.ones(t.size, dtype=bool)
        keep[1:] = (t[1:] != t[:-1]) | (a[1:] != a[:-1]) | (b[1:] != b[:-1])
        n_before = self._t.size
        self._t, self._a, self._b = t[keep], a[keep], b[keep]
        self.n_duplicates += n_before + n_new - self._t.size

    # -------------------------------------------------------------- queries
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
            self._t, self._a, self._b = self._t[cut:], self._a[cut:], self._b[cut:]
        return cut


class LosslessTracker:
    """Knows up to which sim time every published tag has been received.

    The emulator announces, after the tags of each step, a status
    ``(stamp, tags_published)`` with the cumulative count of tags published
    with stamps <= ``stamp``.  When the valid tags received with stamp <=
    ``stamp`` are at least that many, every tag up to ``stamp`` is in,
    whatever order DDS delivered tags and statuses in (tags of later steps
    that overtook earlier ones are not counted for an earlier status).

    Attributes:
        confirmed_ns: the newest status stamp (ns) confirmed complete, or None.
        received: valid tags given to :meth:`add_tag`.
        excess: the most tags ever counted beyond a confirmed status's
            ``tags_published`` (0 when every counted tag was published:
            reconciliation of the totals).
    """

    def __init__(self) -> None:
        self.confirmed_ns: int | None = None
        self.received = 0
        self.excess = 0
        self._base = 0  # tags with stamp <= confirmed_ns
        self._counts: dict[int, int] = {}  # stamp ns -> tags, for stamps > confirmed_ns
        self._pending: deque[tuple[int, int]] = deque()  # (stamp ns, tags_published), increasing stamps
        self.last_status: tuple[int, int] | None = None

    @property
    def confirmed(self) -> float | None:
        """``confirmed_ns`` in s (None before the first confirmed status)."""
        return None if self.confirmed_ns is None else ns_to_seconds(self.confirmed_ns)

    def add_tag(self, stamp_ns: int) -> bool:
        """Count one valid tag; True if this confirmed a newer time."""
        self.received += 1
        if self.confirmed_ns is not None and stamp_ns <= self.confirmed_ns:
            self._base += 1
        else:
            self._counts[stamp_ns] = self._counts.get(stamp_ns, 0) + 1
        if self._pending and self.received >= self._pending[0][1]:
            return self._advance()
        return False

    def add_status(self, stamp_ns: int, tags_published: int) -> bool:
        """Record a status; True if this confirmed a newer time."""
        if self.last_status is not None and stamp_ns <= self.last_status[0]:
            return False  # a repeated or stale status adds nothing
        self.last_status = (stamp_ns, int(tags_published))
        self._pending.append((stamp_ns, int(tags_published)))
        return self._advance()

    def _advance(self) -> bool:
        moved = False
        while self._pending:
            stamp, need = self._pending[0]
            if self.received < need:
                break
            upto = [k for k in self._counts if k <= stamp]
            have = self._base + sum(self._counts[k] for k in upto)
            if have < need:
                break
            for k in upto:
                del self._counts[k]
            self.excess = max(self.excess, have - need)
            self._base = have
            self.confirmed_ns = stamp
            self._pending.popleft()
            moved = True
        return moved

    @property
    def pending_since(self) -> float:
        """Stamp (s) of the oldest unconfirmed status (nan if none is pending)."""
        return ns_to_seconds(self._pending[0][0]) if self._pending else float("nan")

    @property
    def missing(self) -> int:
        """Tags still missing for the oldest unconfirmed status (0 if none is pending)."""
        if not self._pending:
            return 0
        stamp, need = self._pending[0]
        have = self._base + sum(c for k, c in self._counts.items() if k <= stamp)
        return max(0, need - have)
