"""Admission of encounter tags into the map: corroboration, ids, stamps, counts by reason (pure, no rclpy).

``/encounter_tags`` is open to every writer on the DDS domain (the pip build
of Fast DDS has no DDS-Security plugins), so the base station admits only
what the emulated physics can have produced.  :class:`TagFilter` sits in
front of the :class:`~swarm_topo_ros.protocol.lossless_tracker.LosslessTracker`
(it owns it) and decides, for each tag ``(stamp, observer, observed)``:

- **malformed** (counted as dropped too): a stamp that is not a time
  (negative seconds, nanoseconds >= 1e9: ``"invalid stamp"``), observer ==
  observed (``"self encounter"``), an id >= ``n_agents`` of the newest
  ``/swarm/status`` (``"unknown agent"``);
- **not authenticated** (only when the run has a tag key,
  :mod:`~swarm_topo_ros.protocol.tag_auth`): a tag whose ``mac`` is not
  its MAC under the key (``"not authenticated"``);
- **no clock yet**: before the first status a tag cannot be judged; up to
  ``max_unclocked`` of them wait for it, more are refused
  (``"no swarm status yet"``);
- **stamps**: later than the newest status stamp + ``max(lead, one status
  step)`` (``"stamp ahead of the sim clock"``), or at or before the sim time
  the tracker has confirmed lossless, i.e. inside windows already computed
  or queued, whose every real tag is in (``"stamp behind computed windows"``);
- **duplicates**: a tag equal to one already taken (same observer,
  observed, stamp) counts once (``"duplicate"``);
- **corroboration**: every real encounter is two-sided (the emulator
  publishes ``(t, i -> j)`` from biobot i and ``(t, j -> i)`` from biobot j).
  A tag is held until its partner arrives; then both are admitted (returned
  to the caller for the event store, and counted by the tracker).  A tag
  still alone when the tracker confirms its stamp lossless (every real tag
  up to there has arrived, so its partner never will) is refused
  (``"uncorroborated"``).

Only admitted tags are counted for the lossless condition, so foreign tags
can neither make a window look complete early nor inflate the counts; a
foreign copy of a real tag is a duplicate (the event is the same whichever
copy came first).  Reconciliation: admitted tags beyond the emulator's
``tags_published`` at a confirmed time are counted in :attr:`excess` (only a
forged *pair*, both directions with one stamp, gets past corroboration; a
random flood sending both directions forges some by chance).

Every tag given to :meth:`TagFilter.add_tag` is, at any moment, exactly one
of: admitted, held (:attr:`TagFilter.held`), or counted under one reason of
:attr:`TagFilter.rejected`.
"""
from __future__ import annotations

import heapq
from typing import NamedTuple

from ..timebase import NS_PER_S
from .lossless_tracker import LosslessTracker
from .tag_auth import TagAuth

__all__ = [
    "TagFilter", "Admission", "malformed_reason", "REASONS", "MALFORMED_REASONS",
    "INVALID_STAMP", "SELF_ENCOUNTER", "UNKNOWN_AGENT", "NO_STATUS", "AHEAD", "BEHIND", "DUPLICATE",
    "UNCORROBORATED", "UNAUTHENTICATED",
]

INVALID_STAMP = "invalid stamp"
SELF_ENCOUNTER = "self encounter"
UNKNOWN_AGENT = "unknown agent"
UNAUTHENTICATED = "not authenticated"
NO_STATUS = "no swarm status yet"
AHEAD = "stamp ahead of the sim clock"
BEHIND = "stamp behind computed windows"
DUPLICATE = "duplicate"
UNCORROBORATED = "uncorroborated"
#: Every reason a tag is refused for, in report order.
REASONS: tuple[str, ...] = (INVALID_STAMP, SELF_ENCOUNTER, UNKNOWN_AGENT, UNAUTHENTICATED, NO_STATUS, AHEAD,
                            BEHIND, DUPLICATE, UNCORROBORATED)
#: The reasons that make a tag malformed (the base station's ``tags_dropped``).
MALFORMED_REASONS: tuple[str, ...] = (INVALID_STAMP, SELF_ENCOUNTER, UNKNOWN_AGENT)

#: A tag as integers: (stamp ns, observer, observed).
Tag = tuple[int, int, int]


class Admission(NamedTuple):
    """What one input did.

    Attributes:
        tags: tags admitted now (a corroborated pair, both directions; or
            several pairs when buffered tags are judged at the first status).
        confirmed: the tracker confirmed a newer sim time (barcodes may be due).
        reason: why the offered tag was refused at once (None: admitted or held).
    """

    tags: list[Tag]
    confirmed: bool
    reason: str | None = None


def malformed_reason(sec: int, nanosec: int, observer: int, observed: int, n_agents: int | None) -> str | None:
    """The malformed reason of a tag's fields, or None (``n_agents`` None: ids not checked yet)."""
    if sec < 0 or not 0 <= nanosec < NS_PER_S:
        return INVALID_STAMP
    if observer == observed:
        return SELF_ENCOUNTER
    if observer < 0 or observed < 0 or (n_agents is not None and (observer >= n_agents or observed >= n_agents)):
        return UNKNOWN_AGENT
    return None


class TagFilter:
    """Tags in, corroborated tags out, everything else counted by reason (see the module docstring).

    Args:
        lead_ns: how far (ns of sim time) a stamp may be ahead of the newest
            status stamp; the status step (difference of the last two status
            stamps) is allowed whatever this is.
        max_unclocked: tags kept, unjudged, before the first status.
        auth: the run's tag key; None (default) admits tags without checking their ``mac``.

    Attributes:
        tracker: the lossless accounting, fed with admitted tags only.
        rejected: reason -> tags refused (every reason of ``REASONS``, zeros included).
        offered: tags given to :meth:`add_tag`; admitted: tags admitted.
        n_agents: swarm size of the newest status (None before one).
        clock_ns: newest status stamp, ns (None before one).
    """

    def __init__(self, *, lead_ns: int, max_unclocked: int, auth: TagAuth | None = None) -> None:
        if lead_ns < 0 or max_unclocked < 0:
            raise ValueError(f"lead_ns ({lead_ns}) and max_unclocked ({max_unclocked}) must be >= 0")
        self.lead_ns = int(lead_ns)
        self.max_unclocked = int(max_unclocked)
        self.auth = auth
        self.tracker = LosslessTracker()
        self.rejected: dict[str, int] = dict.fromkeys(REASONS, 0)
        self.offered = 0
        self.admitted = 0
        self.n_agents: int | None = None
        self.clock_ns: int | None = None
        self._step_ns = 0
        self._unclocked: list[tuple[int, int, int, int]] = []
        # stamp ns -> {(observer, observed): admitted?}, for stamps after the confirmed time
        self._live: dict[int, dict[tuple[int, int], bool]] = {}
        self._stamps: list[int] = []  # heap of the keys of _live
        self._n_alone = 0  # tags in _live still waiting for their partner

    # ------------------------------------------------------------- counts
    @property
    def held(self) -> int:
        """Tags neither admitted nor refused yet: alone (partner awaited) or waiting for the first status."""
        return self._n_alone + len(self._unclocked)

    @property
    def malformed(self) -> int:
        """Tags refused as malformed (invalid stamp, self encounter, unknown agent)."""
        return sum(self.rejected[r] for r in MALFORMED_REASONS)

    @property
    def excess(self) -> int:
        """Admitted tags beyond the emulator's ``tags_published`` at a confirmed time (0 unless forged pairs)."""
        return self.tracker.excess

    def refusals_since(self, before: dict[str, int]) -> str | None:
        """A report line of the tags refused since the counts ``before`` (reason -> tags), or None if none."""
        new = {r: c - before.get(r, 0) for r, c in self.rejected.items() if c != before.get(r, 0)}
        if not new:
            return None
        return ("refused tags since the last report: " + ", ".join(f"{r} {n}" for r, n in new.items())
                + f" (admitted {self.admitted}, held {self.held}"
                + (f", EXCESS {self.excess} over tags_published" if self.excess else "") + ")")

    # -------------------------------------------------------------- input
    def add_tag(self, sec: int, nanosec: int, observer: int, observed: int, mac: bytes = b"") -> Admission:
        """Judge one tag: stamp ``sec`` s + ``nanosec`` ns, ``observer`` met ``observed``, its ``mac``
        (checked only with :attr:`auth`)."""
        self.offered += 1
        sec, nanosec, observer, observed = int(sec), int(nanosec), int(observer), int(observed)
        reason = malformed_reason(sec, nanosec, observer, observed, self.n_agents)
        if reason is None and self.auth is not None and not self.auth.verify(sec, nanosec, observer, observed, mac):
            reason = UNAUTHENTICATED
        if reason is None and self.clock_ns is None:
            if len(self._unclocked) < self.max_unclocked:
                self._unclocked.append((sec, nanosec, observer, observed))
                return Admission([], False)
            reason = NO_STATUS
        if reason is not None:
            self.rejected[reason] += 1
            return Admission([], False, reason)
        return self._judge(sec * NS_PER_S + nanosec, observer, observed)

    def add_status(self, stamp_ns: int, tags_published: int, n_agents: int) -> Admission:
        """A ``/swarm/status``: the sim clock, the swarm size, the lossless count up to ``stamp_ns``."""
        stamp_ns = int(stamp_ns)
        if self.clock_ns is not None and stamp_ns > self.clock_ns:
            self._step_ns = stamp_ns - self.clock_ns
        self.clock_ns = stamp_ns if self.clock_ns is None else max(self.clock_ns, stamp_ns)
        self.n_agents = int(n_agents)
        admitted: list[Tag] = []
        confirmed = False
        waiting, self._unclocked = self._unclocked, []
        for sec, nanosec, i, j in waiting:  # judged now that ids and stamps can be checked
            reason = malformed_reason(sec, nanosec, i, j, self.n_agents)
            if reason is not None:
                self.rejected[reason] += 1
                continue
            out = self._judge(sec * NS_PER_S + nanosec, i, j)
            admitted += out.tags
            confirmed |= out.confirmed
        if self.tracker.add_status(stamp_ns, int(tags_published)):
            self._purge()
            confirmed = True
        return Admission(admitted, confirmed)

    # ------------------------------------------------------------ helpers
    def _judge(self, t_ns: int, i: int, j: int) -> Admission:
        confirmed_ns = self.tracker.confirmed_ns
        if confirmed_ns is not None and t_ns <= confirmed_ns:
            return self._refuse(BEHIND)
        assert self.clock_ns is not None  # only judged once a status set the clock
        if t_ns > self.clock_ns + max(self.lead_ns, self._step_ns):
            return self._refuse(AHEAD)
        seen = self._live.get(t_ns)
        if seen is None:
            seen = self._live[t_ns] = {}
            heapq.heappush(self._stamps, t_ns)
        if (i, j) in seen:
            return self._refuse(DUPLICATE)
        if seen.get((j, i)) is False:  # its partner is waiting: the encounter is two-sided
            seen[(j, i)] = seen[(i, j)] = True
            self._n_alone -= 1
            self.admitted += 2
            moved = self.tracker.add_tag(t_ns)
            moved = self.tracker.add_tag(t_ns) or moved
            if moved:
                self._purge()
            return Admission([(t_ns, j, i), (t_ns, i, j)], moved)
        seen[(i, j)] = False
        self._n_alone += 1
        return Admission([], False)

    def _refuse(self, reason: str) -> Admission:
        self.rejected[reason] += 1
        return Admission([], False, reason)

    def _purge(self) -> None:
        """Refuse the tags still alone at or before the confirmed time; forget that time's tags."""
        confirmed_ns = self.tracker.confirmed_ns
        assert confirmed_ns is not None  # purged only after a confirmed time
        while self._stamps and self._stamps[0] <= confirmed_ns:
            seen = self._live.pop(heapq.heappop(self._stamps))
            alone = sum(1 for ok in seen.values() if not ok)
            self.rejected[UNCORROBORATED] += alone
            self._n_alone -= alone
