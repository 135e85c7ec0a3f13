"""Preloading a restarted base station from the bag recorded so far (rclpy imported lazily).

(The base station's ROS parameter for this is ``seed_bag``; "seed" there
means preloading, not the random seed.)

A base station restarted mid-run has missed every tag published while it
was down; the recorder has not.  :func:`preload_base_station` replays the
bag's tags (``ROS.tag_topic``, or every shard of a sharded run), status (``ROS.status_topic``) and phase
(``ROS.phase_topic``) messages, in the recorder's receive order, through the
node's public ``ingest_tag`` / ``ingest_status`` / ``ingest_phase``, so its
event store, lossless accounting, phases and barcode schedule are exactly
those of a station that never stopped; it then recomputes (and republishes,
identical) every barcode up to the time the bag confirms, and goes on live.

Overlap and gap with the live subscription (wall times, ns since the epoch):

- gap: a tag published before the station subscribed must be in the bag
  file when it is read.  The bag is read ``settle_s`` wall seconds after
  the station subscribed (default 1.0 s, more than the recorder's 0.5 s
  flush period), so the recorder has received and flushed it;
- overlap: a tag published after the station subscribed arrives live *and*
  may be in the bag.  Each tag ``(stamp, observer, observed)`` is published
  once per run, so the returned predicate drops a live tag equal to one
  taken from the bag with a receive time (log time) in the last
  ``overlap_s`` s before the read; the lossless count is never inflated.
"""
from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

from ..defaults import ROS
from ..protocol.tag_cdr import current_tag_cdr
from ..timebase import ns_to_seconds, seconds_to_ns
from .open import open_bag
from .types import PHASE_TYPE, STATUS_TYPE, TAG_TYPE

__all__ = ["preload_base_station"]


def preload_base_station(node, bag_path: str | Path, *, settle_s: float = 1.0, overlap_s: float = 5.0,
                         subscribed_ns: int | None = None) -> Callable[[object], bool]:
    """Feed ``bag_path``'s tags, statuses and phases to a ``BaseStationNode`` (call at the end of its __init__).

    Args:
        node: the base station (its public ``ingest_tag``, ``ingest_status``, ``ingest_phase`` are used).
        bag_path: the bag being recorded (may be incomplete: read as far as flushed).
        settle_s: wall s after ``subscribed_ns`` to wait before reading the bag (see the module docstring).
        overlap_s: live tags equal to bag tags received within this many wall s before the read are dropped.
        subscribed_ns: wall time (ns since the epoch) the station subscribed (default: now).

    Returns:
        ``is_duplicate(msg) -> bool``, for the first line of the live ``ingest_tag``: True (once) for a
        live ``EncounterTag`` equal to a recently recorded one.

    Raises:
        BagError: not a readable bag, or no tag topic / a topic of another type in it.
    """
    from rclpy.serialization import deserialize_message

    from swarm_topo_msgs.msg import ControllerPhase, EncounterTag, SwarmStatus

    subscribed_ns = time.time_ns() if subscribed_ns is None else int(subscribed_ns)
    wait = settle_s - ns_to_seconds(time.time_ns() - subscribed_ns)
    if wait > 0:
        time.sleep(wait)
    read_ns = time.time_ns()
    bag = open_bag(bag_path)
    tag_topics = set(bag.require_tags(TAG_TYPE))  # every shard of a sharded run
    handlers = {t: (EncounterTag, node.ingest_tag) for t in sorted(tag_topics)}
    if ROS.status_topic in bag.topics:
        bag.require(ROS.status_topic, STATUS_TYPE)
        handlers[ROS.status_topic] = (SwarmStatus, node.ingest_status)
    if ROS.phase_topic in bag.topics:
        bag.require(ROS.phase_topic, PHASE_TYPE)
        handlers[ROS.phase_topic] = (ControllerPhase, node.ingest_phase)
    recent: set[tuple[int, int, int, int]] = set()
    cut = min(read_ns, subscribed_ns) - seconds_to_ns(overlap_s)
    counts = dict.fromkeys(handlers, 0)
    for topic, log_ns, data in bag.messages(list(handlers)):
        cls, ingest = handlers[topic]
        is_tag = topic in tag_topics
        msg = deserialize_message(current_tag_cdr(data) if is_tag else data, cls)
        ingest(msg)
        counts[topic] += 1
        if is_tag and log_ns >= cut:
            recent.add((msg.stamp.sec, msg.stamp.nanosec, msg.observer, msg.observed))
    node.get_logger().info(f"preloaded from {bag.path}{'' if bag.complete else ' (being recorded)'}: "
                           + ", ".join(f"{t} {n}" for t, n in counts.items())
                           + f"; confirmed up to {node.tracker.confirmed} s")

    def is_duplicate(msg) -> bool:
        if not recent:
            return False
        key = (msg.stamp.sec, msg.stamp.nanosec, msg.observer, msg.observed)
        if key in recent:
            recent.discard(key)
            return True
        return False

    return is_duplicate
