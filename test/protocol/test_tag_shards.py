"""Encounter tags over several topics (pure): topics, round robin, the count a launcher picks, bag topics."""
from __future__ import annotations

import pytest

from swarm_topo_ros.defaults import ROS
from swarm_topo_ros.protocol.tag_shards import (
    is_tag_topic,
    shard_of,
    shards_for,
    shards_in,
    tag_topic,
    tag_topics,
    tag_topics_in,
    validate_shards,
)


def test_one_shard_is_the_topic_of_before_and_k_shards_are_numbered_topics():
    assert tag_topics(1) == (ROS.tag_topic,) == ("/encounter_tags",)
    assert tag_topics(3) == ("/encounter_tags/shard_0", "/encounter_tags/shard_1", "/encounter_tags/shard_2")
    assert tag_topic(2, 3) == "/encounter_tags/shard_2"
    with pytest.raises(ValueError, match="outside"):
        tag_topic(3, 3)


def test_biobots_are_dealt_round_robin_so_no_shard_has_more_than_its_share():
    n, k = 1000, 4
    counts = [sum(1 for i in range(n) if shard_of(i, k) == s) for s in range(k)]
    assert counts == [250, 250, 250, 250] and all(shard_of(i, 1) == 0 for i in range(10))
    # the launcher's default: one shard per ROS.max_writers_per_tag_reader (250) biobots
    assert [shards_for(n) for n in (2, 250, 251, 500, 1000, 1001)] == [1, 1, 2, 2, 4, 5]


def test_bad_shard_counts_are_refused_with_the_value():
    assert validate_shards(2, biobots=2) == 2
    for bad in (0, -1, 1.5, "2", True, None):
        with pytest.raises(ValueError, match="integer >= 1"):
            validate_shards(bad)
    with pytest.raises(ValueError, match="more than the 3 biobots"):
        validate_shards(4, biobots=3)


def test_tag_topics_are_found_among_a_bags_topics_in_shard_order():
    names = ["/clock", "/encounter_tags/shard_10", "/encounter_tags/shard_2", "/encounter_tags/shard_x",
             "/encounter_tags/shard_02", "/encounter_tags_other", "/swarm/status"]
    assert tag_topics_in(names) == ["/encounter_tags/shard_2", "/encounter_tags/shard_10"]
    assert is_tag_topic("/encounter_tags") and not is_tag_topic("/encounter_tags/shard_")
    assert shards_in(names) == 11  # shards 0-1 and 3-9 published nothing (a topic enters a bag with a message)
    assert shards_in(["/encounter_tags", "/clock"]) == 1 == shards_in(["/clock"])
    with pytest.raises(ValueError, match="not one run"):
        shards_in(["/encounter_tags", "/encounter_tags/shard_0"])
