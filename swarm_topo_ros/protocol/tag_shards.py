"""Encounter tags over several topics: which biobot publishes where, and which topics hold tags (pure).

One DDS reader does not carry 1000 writers: its cost per tag grows with its
matched writers (Fast DDS walks them per heartbeat and per sample; issue 24,
docs/ros_graph.md "Swarm size").  With ``tag_shards`` K > 1 the tags travel
on K topics, ``/encounter_tags/shard_0`` ... ``/encounter_tags/shard_{K-1}``:
biobot i publishes on shard ``i mod K`` (round robin, so no shard holds more
than ``ceil(n / K)`` writers), and the base station and the recorder keep one
reader per shard.  Every reader feeds the same event store, tag admission and
lossless accounting, so a run's map and counts do not depend on K.  K = 1,
the default, is the single topic ``/encounter_tags`` of before.

``ros2 topic echo /encounter_tags/shard_0`` shows one shard's tags; a bag
holds one topic per shard, which :func:`tag_topics_in` finds again.
"""
from __future__ import annotations

import math
import re
from collections.abc import Iterable

from ..defaults import ROS

__all__ = ["SHARD_PREFIX", "is_tag_topic", "shard_of", "shards_for", "shards_in", "tag_topic", "tag_topics",
           "tag_topics_in", "validate_shards"]

#: Prefix of the shard topics (``/encounter_tags/shard_`` + index).
SHARD_PREFIX = ROS.tag_topic + "/shard_"
_SHARD = re.compile(re.escape(SHARD_PREFIX) + r"(0|[1-9][0-9]*)")


def validate_shards(shards: object, biobots: int | None = None) -> int:
    """``shards`` as an int >= 1 (at most ``biobots`` when given); ``ValueError`` naming the value."""
    if isinstance(shards, bool) or not isinstance(shards, int) or shards < 1:
        raise ValueError(f"tag_shards must be an integer >= 1, got {shards!r}")
    if biobots is not None and shards > max(1, int(biobots)):
        raise ValueError(f"tag_shards {shards} is more than the {biobots} biobots (a shard without a writer)")
    return int(shards)


def tag_topic(shard: int, shards: int) -> str:
    """The topic of shard ``shard`` of ``shards`` (``/encounter_tags`` when there is one)."""
    if not 0 <= shard < shards:
        raise ValueError(f"shard {shard} outside 0..{shards - 1}")
    return ROS.tag_topic if shards == 1 else f"{SHARD_PREFIX}{shard}"


def tag_topics(shards: int) -> tuple[str, ...]:
    """Every tag topic of a run with ``shards`` shards, in shard order."""
    return tuple(tag_topic(k, shards) for k in range(validate_shards(shards)))


def shard_of(index: int, shards: int) -> int:
    """The shard biobot ``index`` publishes on (round robin)."""
    return int(index) % int(shards)


def shards_for(biobots: int, writers_per_reader: int = ROS.max_writers_per_tag_reader) -> int:
    """The fewest shards that keep every reader at or under ``writers_per_reader`` writers."""
    return max(1, math.ceil(int(biobots) / int(writers_per_reader)))


def is_tag_topic(name: str) -> bool:
    """Whether ``name`` is ``/encounter_tags`` or one of its shard topics."""
    return name == ROS.tag_topic or _SHARD.fullmatch(name) is not None


def tag_topics_in(names: Iterable[str]) -> list[str]:
    """The tag topics among ``names`` (e.g. a bag's topics): ``/encounter_tags`` first, then the shards by
    index."""
    found = [n for n in names if is_tag_topic(n)]
    return sorted(found, key=lambda n: -1 if n == ROS.tag_topic else int(n[len(SHARD_PREFIX):]))


def shards_in(names: Iterable[str]) -> int:
    """The shard count of the run whose tag topics are among ``names``: 1 for ``/encounter_tags`` (or
    none), else the highest shard index + 1 (a shard that published nothing never entered the bag).
    ``ValueError`` when both kinds are there (two runs' tags in one bag)."""
    found = tag_topics_in(names)
    shards = [n for n in found if n != ROS.tag_topic]
    if shards and len(found) > len(shards):
        raise ValueError(f"tags on both {ROS.tag_topic} and its shards {', '.join(shards)}: not one run")
    return 1 + max((int(n[len(SHARD_PREFIX):]) for n in shards), default=0)
