"""The launcher's check of a recorded run's bag, once the recorder has closed it (pure, no rclpy).

The bag is read back (:func:`~swarm_topo_ros.bag.open_bag`, the counts of the
file itself) and held against what the run published, as the run monitor saw
it: every tag of the last ``/swarm/status`` (``tags_published``, over every
tag shard of a sharded run), and at
least the barcodes the monitor received.  The bag's own last status must
also be the run's (a recorder that stopped taking statuses has an old one),
and the bag's tags must cover it (:func:`~swarm_topo_ros.bag.bag_shortfall`).
"""
from __future__ import annotations

from pathlib import Path

from swarm_topo_ros.bag import BagError, bag_shortfall, open_bag
from swarm_topo_ros.defaults import ROS

__all__ = ["check_bag"]


def check_bag(path: Path | str, tags_published: int, barcodes: int) -> tuple[dict, list[str]]:
    """``(counts, problems)`` of the bag at ``path`` against a run that published ``tags_published`` tags
    and ``barcodes`` barcodes (as the run monitor received them).

    ``counts``: topic -> messages in the bag, plus ``tags_missing`` (None if the bag has no status).
    ``problems``: one line for each shortfall (empty: the bag is whole).
    """
    try:
        bag = open_bag(path)
    except BagError as exc:
        return {}, [f"the bag {path} cannot be read: {exc}"]
    counts: dict = {name: t.count for name, t in sorted(bag.topics.items())}
    problems = [f"the bag {path}: {p}" for p in bag.problems]
    tags = sum(counts[t] for t in bag.tag_topics)  # /encounter_tags, or every shard of a sharded run
    if tags < tags_published:
        problems.append(f"the bag {path} holds {tags} of the {tags_published} tags published "
                        f"({tags_published - tags} missing)")
    if counts.get(ROS.barcode_topic, 0) < barcodes:
        problems.append(f"the bag {path} holds {counts.get(ROS.barcode_topic, 0)} of the {barcodes} barcodes "
                        "the run monitor received")
    short = bag_shortfall(bag)
    counts["tags_missing"] = None if short is None else short.missing
    if short is None:
        problems.append(f"the bag {path} holds no /swarm/status")
    elif short.missing and tags >= tags_published:  # the count alone did not show it
        problems.append(f"the bag {path}: {short.describe()}")
    elif short.tags_published < tags_published:
        problems.append(f"the bag {path}: its last /swarm/status counts {short.tags_published} tags, the run's "
                        f"{tags_published}")
    return counts, problems
