"""Lossless accounting: up to which sim time every tag the emulator published has arrived (pure, no rclpy).

The synchronisation protocol of ``docs/ros_graph.md``: the emulator's
``/swarm/status`` counts the tags it has published up to a stamp; the base
station (through :class:`~swarm_topo_ros.protocol.tag_admission.TagFilter`)
and the recorder (``bag/coverage.py``) count what they took.  Times in
integer ns of sim time.
"""
from __future__ import annotations

from collections import deque

from ..timebase import ns_to_seconds, seconds_to_ns

__all__ = ["LosslessTracker"]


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
        excess_spans: the intervals ``(previous confirmed stamp, stamp]`` (ns; the first one starts at
            None: the run's start) over which the surplus of counted over published tags grew: the
            stamps of the tags no status accounts for lie in them.
    """

    def __init__(self) -> None:
        self.confirmed_ns: int | None = None
        self.received = 0
        self.excess = 0
        self.excess_spans: list[tuple[int | None, int]] = []
        self._surplus = 0  # counted - published at the newest confirmed status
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
            if have - need > self._surplus:
                self.excess_spans.append((self.confirmed_ns, stamp))
            self._surplus = have - need
            self._base = have
            self.confirmed_ns = stamp
            self._pending.popleft()
            moved = True
        return moved

    def excess_in(self, t0: float, t1: float) -> bool:
        """Whether tags no status accounts for have stamps that may lie in [t0, t1] (s)."""
        lo_ns, hi_ns = seconds_to_ns(t0), seconds_to_ns(t1)
        return any((a is None or a < hi_ns) and b >= lo_ns for a, b in self.excess_spans)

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

    def stall_report(self) -> str:
        """What the lossless condition waits for, as a log line (tags missing, up to when, the newest status)."""
        st = self.last_status
        return (f"{self.missing} tags missing up to sim t = {self.pending_since:g} s (latest status "
                f"{ns_to_seconds(st[0]) if st else float('nan'):g} s); no barcode until they arrive.")
