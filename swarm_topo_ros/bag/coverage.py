"""Does a recording hold every published tag?  The recorder's running account and a bag's after-the-fact check.

Pure (no rclpy): the recorder node, the launcher, ``bag-info``, ``analyze`` and
``replay`` all use these two rules, written once here.

- :class:`RecordingProgress` is the recorder's account while it records.  It
  reads only what the recorder writes, the serialized CDR bytes (never
  deserialized with rclpy): the leading ``builtin_interfaces/Time`` stamp of
  each ``EncounterTag`` and each ``SwarmStatus`` and the status's
  ``tags_published``.  The same
  :class:`~swarm_topo_ros.protocol.lossless_tracker.LosslessTracker` that the
  base station runs then says through which sim time the bag holds every
  published tag (``confirmed_ns``).  The emulator's recorder hold and the
  launcher's completion check read it from the recorder's
  ``/recorder/status``.
- :func:`tag_shortfall` is the check of a finished bag: with the newest status
  ``(S, P)`` in the bag, the tags stamped at or before ``S`` must number at
  least ``P``.  ``max(0, P - count)`` tags are missing.  :func:`bag_shortfall`
  applies it to an opened bag (``bag-info``, ``analyze``, ``replay``, the
  launcher).

Times are integer ns (stamps), counts are tags.
"""
from __future__ import annotations

import struct
from dataclasses import dataclass

import numpy as np

from ..protocol.lossless_tracker import LosslessTracker

__all__ = ["CdrError", "RecordingProgress", "Shortfall", "bag_shortfall", "cdr_stamp_ns", "cdr_status",
           "tag_shortfall"]

#: CDR encapsulation kinds (the first two bytes): plain CDR big / little endian.
_CDR_BE, _CDR_LE = b"\x00\x00", b"\x00\x01"


class CdrError(ValueError):
    """Bytes that are not a plain-CDR message with a leading stamp (too short, or another encapsulation)."""


def _order(data: bytes) -> str:
    head = bytes(data[:2])
    if head == _CDR_LE:
        return "<"
    if head == _CDR_BE:
        return ">"
    raise CdrError(f"not plain CDR (encapsulation {head.hex() or 'missing'})")


def cdr_stamp_ns(data: bytes) -> int:
    """The leading ``builtin_interfaces/Time`` of a CDR message (EncounterTag, SwarmStatus), ns."""
    if len(data) < 12:
        raise CdrError(f"{len(data)} bytes: too short for a stamp")
    sec, nanosec = struct.unpack_from(_order(data) + "iI", data, 4)
    return int(sec) * 1_000_000_000 + int(nanosec)


def cdr_status(data: bytes) -> tuple[int, int]:
    """``(stamp ns, tags_published)`` of a ``SwarmStatus`` in CDR (stamp at byte 4, the uint64 at byte 12)."""
    if len(data) < 20:
        raise CdrError(f"{len(data)} bytes: too short for a SwarmStatus")
    return cdr_stamp_ns(data), int(struct.unpack_from(_order(data) + "Q", data, 12)[0])


class RecordingProgress:
    """What a recorder has written so far, and through which sim time that is every published tag.

    Attributes:
        tags: tag messages counted (every one written, malformed ones too).
        statuses: status messages counted.
        malformed: messages whose stamp could not be read (written all the same; not in the account).
        tracker: the :class:`LosslessTracker` of the tags and statuses.
    """

    def __init__(self) -> None:
        self.tracker = LosslessTracker()
        self.tags = 0
        self.statuses = 0
        self.malformed = 0

    @property
    def tags_published(self) -> int:
        """``tags_published`` of the newest status (0 before one)."""
        last = self.tracker.last_status
        return 0 if last is None else last[1]

    @property
    def confirmed_ns(self) -> int | None:
        """The newest status stamp (ns) through which every published tag is written (None before one)."""
        return self.tracker.confirmed_ns

    def add_tag(self, data: bytes) -> None:
        """One serialized EncounterTag, as written to the bag."""
        self.tags += 1
        try:
            stamp = cdr_stamp_ns(data)
        except CdrError:
            self.malformed += 1
            return
        self.tracker.add_tag(stamp)

    def add_status(self, data: bytes) -> None:
        """One serialized SwarmStatus, as written to the bag."""
        self.statuses += 1
        try:
            stamp, published = cdr_status(data)
        except CdrError:
            self.malformed += 1
            return
        self.tracker.add_status(stamp, published)

    def caught_up(self) -> bool:
        """True when every tag of the newest status is written (and at least one status came)."""
        last = self.tracker.last_status
        return last is not None and self.confirmed_ns == last[0]


@dataclass(frozen=True)
class Shortfall:
    """A bag's tags against its own newest status.

    Attributes:
        status_stamp_ns: stamp of the newest status, ns.
        tags_published: that status's ``tags_published``.
        tags_upto: tags in the bag stamped at or before it.
        missing: ``max(0, tags_published - tags_upto)``: tags the bag lacks.
    """

    status_stamp_ns: int
    tags_published: int
    tags_upto: int
    missing: int

    def describe(self) -> str:
        """One line for a report: how many tags are missing, against what."""
        pct = 100.0 * self.missing / self.tags_published if self.tags_published else 0.0
        return (f"the bag holds {self.tags_upto} of the {self.tags_published} tags its last /swarm/status "
                f"(sim t {self.status_stamp_ns / 1e9:.3f} s) counts: {self.missing} missing ({pct:.1f} %)")


def tag_shortfall(tag_stamps_ns: np.ndarray, status_stamp_ns: int, tags_published: int) -> Shortfall:
    """The check of a finished bag: ``tag_stamps_ns`` (n,) int64 stamps of its tags (raw, duplicates kept),
    against its newest status ``(status_stamp_ns, tags_published)``."""
    upto = int(np.count_nonzero(np.asarray(tag_stamps_ns, dtype=np.int64) <= int(status_stamp_ns)))
    return Shortfall(int(status_stamp_ns), int(tags_published), upto, max(0, int(tags_published) - upto))


def bag_shortfall(bag, tag_stamps_ns: np.ndarray | None = None, statuses: list | None = None) -> Shortfall | None:
    """:func:`tag_shortfall` of an opened :class:`~swarm_topo_ros.bag.bag.Bag` against its own newest
    ``/swarm/status`` (None when it has no status).  A caller that has already read the bag's tag stamps
    (``read_tags(bag)[0]``) or its statuses (``read_statuses(bag)``) passes them, and they are not read again."""
    from ..timebase import stamp_to_ns
    from .decode import read_statuses, read_tags

    statuses = read_statuses(bag) if statuses is None else statuses
    if not statuses:
        return None
    last = max(statuses, key=lambda m: (m.stamp.sec, m.stamp.nanosec))
    if tag_stamps_ns is None:
        tag_stamps_ns = read_tags(bag)[0] if bag.tag_topics else np.zeros(0, dtype=np.int64)
    return tag_shortfall(tag_stamps_ns, stamp_to_ns(last.stamp.sec, last.stamp.nanosec), int(last.tags_published))
