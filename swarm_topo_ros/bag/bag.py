"""An opened bag: :class:`Bag` (topics, counts, messages in log-time order) and the bag errors (pure, no rclpy).

A :class:`Bag` is made by :func:`~swarm_topo_ros.bag.open.open_bag`; this
module only holds what it found.  Times:

- log times (``Bag.start_ns``, ``Bag.end_ns``, the ``log_time_ns`` of
  :meth:`Bag.messages`) are the recorder's *receive* time, integer ns since
  the epoch (wall clock), as ``ros2 bag record`` stamps them;
- :attr:`Bag.duration_s` is their span in s;
- the sim time of a message is inside the message (decoded by
  :mod:`.decode`), never a log time.
"""
from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from ..defaults import ROS
from ..protocol.tag_shards import tag_topics_in
from ..timebase import ns_to_seconds
from .mcap_scan import McapScan

__all__ = ["Bag", "BagTopic", "BagError", "BagTopicError"]


class BagError(ValueError):
    """The path is not a readable bag (names the path and the cause)."""


class BagTopicError(BagError):
    """A topic the caller needs is not in the bag, or has another type."""


@dataclass(frozen=True)
class BagTopic:
    """One topic of a bag: name, type (``pkg/msg/Type``), messages found, RIHS01 hash, QoS offered."""

    name: str
    type: str
    count: int
    type_hash: str = ""
    serialization_format: str = "cdr"
    offered_qos_profiles: tuple = ()


@dataclass
class Bag:
    """A bag opened for reading.

    Attributes:
        path: the bag directory.
        storage_files: the storage files read (``.mcap`` / ``.db3``).
        topics: name -> :class:`BagTopic` (with the message counts actually found).
        message_count: messages found.
        start_ns, end_ns: first and last log time found, ns (0 if empty).
        complete: True if the bag is closed and its metadata.yaml matches it.
        problems: why it is not complete (missing/stale metadata.yaml, cut-off MCAP).
        metadata: the parsed metadata.yaml (None if missing or unreadable).
        scans: one :class:`~swarm_topo_ros.bag.mcap_scan.McapScan` per ``.mcap`` file
            (empty for a bag read by rosbags alone, e.g. sqlite3).
    """

    path: Path
    storage_files: list[Path]
    topics: dict[str, BagTopic]
    message_count: int
    start_ns: int
    end_ns: int
    complete: bool
    problems: list[str] = field(default_factory=list)
    metadata: dict | None = None
    _messages: list | None = field(default=None, repr=False)  # scanned: (log_ns, topic, data) by log time
    scans: list[McapScan] = field(default_factory=list, repr=False)

    @property
    def duration_s(self) -> float:
        """Span of the log times, s (0.0 for an empty bag)."""
        return float(ns_to_seconds(self.end_ns - self.start_ns)) if self.message_count else 0.0

    @property
    def truncated(self) -> bool:
        """True if a storage file is cut off (its writer was killed): messages after the cut are lost."""
        return any(not s.complete for s in self.scans)

    def messages(self, topics: Sequence[str] | None = None) -> Iterator[tuple[str, int, bytes]]:
        """``(topic, log_time_ns, cdr_bytes)`` in log-time order (only ``topics`` if given)."""
        want = None if topics is None else set(topics)
        if self._messages is not None:
            for log_ns, topic, data in self._messages:
                if want is None or topic in want:
                    yield topic, log_ns, data
            return
        from rosbags.rosbag2 import Reader

        with Reader(self.path) as reader:
            conns = [c for c in reader.connections if want is None or c.topic in want]
            if not conns:
                return
            for conn, ts, raw in reader.messages(connections=conns):
                yield conn.topic, int(ts), bytes(raw)

    def require(self, topic: str, msgtype: str) -> BagTopic:
        """The topic, or :class:`BagTopicError` naming what is missing and what the bag has."""
        have = self.topics.get(topic)
        if have is None:
            raise BagTopicError(f"{self.path}: no topic {topic} (type {msgtype}) in the bag; it has "
                                f"{self.topic_list()}")
        if have.type != msgtype:
            raise BagTopicError(f"{self.path}: topic {topic} has type {have.type}, expected {msgtype}; the "
                                f"bag has {self.topic_list()}")
        return have

    @property
    def tag_topics(self) -> list[str]:
        """The bag's encounter-tag topics: ``/encounter_tags``, or the shards of a sharded run
        (``protocol/tag_shards.py``)."""
        return tag_topics_in(self.topics)

    def require_tags(self, msgtype: str) -> list[str]:
        """:attr:`tag_topics`, each of type ``msgtype``; :class:`BagTopicError` when there is none (named as
        ``/encounter_tags``) or one has another type."""
        topics = self.tag_topics
        if not topics:
            self.require(ROS.tag_topic, msgtype)
        for t in topics:
            self.require(t, msgtype)
        return topics

    def topic_list(self) -> str:
        """The topics as one line: ``name (type, N messages), ...`` by name, or ``no topics at all``."""
        if not self.topics:
            return "no topics at all"
        return ", ".join(f"{t.name} ({t.type}, {t.count} messages)"
                         for t in sorted(self.topics.values(), key=lambda t: t.name))
