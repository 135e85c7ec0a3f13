"""The launcher's check of a recorded run's bag (launch/bag_check.py)."""
from __future__ import annotations

from tag_bags import write_tag_bag

from swarm_topo_ros.defaults import ROS
from swarm_topo_ros.launch.bag_check import check_bag


def test_a_whole_bag_has_no_problem(tmp_path):
    counts, problems = check_bag(write_tag_bag(tmp_path / "bag"), tags_published=60, barcodes=0)
    assert problems == [] and counts[ROS.tag_topic] == 60 and counts["tags_missing"] == 0


def test_a_short_bag_is_named_with_its_counts(tmp_path):
    bag = write_tag_bag(tmp_path / "bag", steps=30, keep=20)
    counts, problems = check_bag(bag, tags_published=60, barcodes=2)
    assert counts[ROS.tag_topic] == 40 and counts["tags_missing"] == 20
    assert f"the bag {bag} holds 40 of the 60 tags published (20 missing)" in problems
    assert f"the bag {bag} holds 0 of the 2 barcodes the run monitor received" in problems


def test_a_bag_whose_statuses_stopped_early_is_short_of_the_run(tmp_path):
    # every tag of its own last status, but the run published more after the recorder stopped taking them
    bag = write_tag_bag(tmp_path / "bag", steps=30)
    _counts, problems = check_bag(bag, tags_published=80, barcodes=0)
    assert any("holds 60 of the 80 tags published" in p for p in problems)


def test_a_missing_bag_is_a_problem_not_an_error(tmp_path):
    counts, problems = check_bag(tmp_path / "nothing", tags_published=1, barcodes=0)
    assert counts == {} and len(problems) == 1 and "cannot be read" in problems[0]


def test_the_tags_of_every_shard_count(tmp_path):
    """A sharded run's bag holds its tags on /encounter_tags/shard_K: all of them are the run's tags."""
    bag = write_tag_bag(tmp_path / "whole", shards=2)
    counts, problems = check_bag(bag, tags_published=60, barcodes=0)
    assert problems == [] and ROS.tag_topic not in counts
    assert counts["/encounter_tags/shard_0"] + counts["/encounter_tags/shard_1"] == 60 and counts["tags_missing"] == 0
    short = write_tag_bag(tmp_path / "short", steps=30, keep=20, shards=2)
    _counts, problems = check_bag(short, tags_published=60, barcodes=0)
    assert f"the bag {short} holds 40 of the 60 tags published (20 missing)" in problems
