"""Decoding a bag's messages: encounter tags, events, statuses, phases (pure: rosbags + numpy, no rclpy).

- :func:`read_tags`: every ``swarm_topo_msgs/msg/EncounterTag`` of the tag
  topics (``ROS.tag_topic``, or the shards of a sharded run) as three int64 arrays of shape ``(n,)``:
  ``t_ns`` (the tag's stamp, sim time in integer ns), ``observer``,
  ``observed``; in log-time order, raw (duplicates kept; the ``mac`` is not
  read: a bag's integrity is its CRCs').  The common CDR layouts (little
  endian, 36 bytes; 20 in bags recorded before tags had a ``mac``) are
  decoded vectorised, anything else message by message with rosbags;
- :func:`read_events`: the canonical :class:`~swarm_topo_ros.events.Events`
  of those tags (t in s, sorted, deduplicated, ``a < b``): two tags of an
  encounter, or one tag recorded twice, are one event, whatever the other
  topics or the order of the messages;
- :func:`read_statuses` / :func:`read_phases`: the ``SwarmStatus`` /
  ``ControllerPhase`` messages as rosbags objects (stamps ``sec``/``nanosec``).

A bag without the tag topic, or with another type on it, raises
:class:`~swarm_topo_ros.bag.bag.BagTopicError` naming what is missing and
listing what the bag has.  Every time conversion is :mod:`swarm_topo_ros.timebase`'s.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..defaults import ROS
from ..events import Events
from ..protocol.tag_cdr import TAG_CDR_BYTES
from ..timebase import NS_PER_S, ns_to_seconds, stamp_to_ns
from .bag import Bag
from .open import open_bag
from .types import PHASE_TYPE, STATUS_TYPE, TAG_TYPE, typestore

__all__ = ["deserialize", "read_tags", "read_events", "read_statuses", "read_phases"]


def deserialize(data: bytes, msgtype: str):
    """A rosbags message object (pure Python) from CDR bytes of ``msgtype`` (``pkg/msg/Type``)."""
    return typestore().deserialize_cdr(data, msgtype)


def _as_bag(bag: Bag | str | Path) -> Bag:
    return bag if isinstance(bag, Bag) else open_bag(bag)


def _tags_fast(datas: list[bytes]) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """Vectorised decode of EncounterTag CDR (little endian, every message of one of the ``TAG_CDR_BYTES``
    sizes); None if any message differs.

    Returns ``(t_ns, observer, observed)``, int64 arrays of shape ``(len(datas),)``.
    """
    size = len(datas[0]) if datas else 0
    if size not in TAG_CDR_BYTES or any(len(d) != size for d in datas):
        return None
    arr = np.frombuffer(b"".join(datas), dtype=np.uint8).reshape(-1, size)
    if not np.all((arr[:, 0] == 0) & (arr[:, 1] == 1)):  # CDR_LE encapsulation header 00 01
        return None
    words = arr[:, 4:20].copy().view("<u4")  # sec (int32), nanosec, observer, observed
    sec = words[:, 0].view("<i4").astype(np.int64)
    # timebase.stamp_to_ns, vectorised (it takes scalars only)
    t_ns = sec * NS_PER_S + words[:, 1].astype(np.int64)
    return t_ns, words[:, 2].astype(np.int64), words[:, 3].astype(np.int64)


def read_tags(bag: Bag | str | Path, topic: str | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every tag of ``topic`` (None: of every tag topic of the bag, the shards of a sharded run merged,
    ``Bag.tag_topics``) as ``(t_ns, observer, observed)``, int64 arrays of shape ``(n,)``.

    ``t_ns`` is the tag's stamp (sim time, ns); log-time order; raw (duplicates and malformed tags kept).
    """
    bag = _as_bag(bag)
    if topic is None:
        topics = bag.require_tags(TAG_TYPE)
    else:
        bag.require(topic, TAG_TYPE)
        topics = [topic]
    datas = [d for _t, _ts, d in bag.messages(topics)]
    if not datas:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    fast = _tags_fast(datas)
    if fast is not None:
        return fast
    rows = np.empty((len(datas), 3), dtype=np.int64)
    for k, d in enumerate(datas):
        m = deserialize(d, TAG_TYPE)
        rows[k] = (stamp_to_ns(m.stamp.sec, m.stamp.nanosec), m.observer, m.observed)
    return rows[:, 0].copy(), rows[:, 1].copy(), rows[:, 2].copy()


def read_events(bag: Bag | str | Path, topic: str | None = None) -> Events:
    """Canonical :class:`Events` (sorted, deduplicated, ``a < b``) of the bag's encounter tags (t in s).

    Tags with observer == observed (malformed) are left out, as the base station drops them.
    """
    t_ns, i, j = read_tags(bag, topic)
    ok = i != j
    return Events.from_arrays(ns_to_seconds(t_ns[ok]), i[ok], j[ok]).canonical()


def read_statuses(bag: Bag | str | Path, topic: str = ROS.status_topic) -> list:
    """The SwarmStatus messages (rosbags objects) in log-time order; [] if the topic is absent."""
    return _read_all(_as_bag(bag), topic, STATUS_TYPE)


def read_phases(bag: Bag | str | Path, topic: str = ROS.phase_topic) -> list:
    """The ControllerPhase messages (rosbags objects) in log-time order; [] if the topic is absent."""
    return _read_all(_as_bag(bag), topic, PHASE_TYPE)


def _read_all(bag: Bag, topic: str, msgtype: str) -> list:
    """Every message of ``topic`` decoded as ``msgtype``; [] if absent, BagTopicError if of another type."""
    if topic not in bag.topics:
        return []
    bag.require(topic, msgtype)
    return [deserialize(d, msgtype) for _t, _ts, d in bag.messages([topic])]
