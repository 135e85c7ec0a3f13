"""``bag-info``: what a bag holds, as JSON-native facts (:func:`bag_info`) and as text (:func:`format_info`).

The facts are those of ``ros2 bag info`` (files, size, topics, types,
counts, log-time span in ns and its duration in s) plus, when the bag has
them, the encounter tags (count, events, sim-time span in s) and the last
swarm status (sim time in s, ``tags_published``, agents).  Pure, no rclpy.

A bag is complete when its files are intact (``Bag.complete``: closed by the
recorder, or repaired) *and* it holds every tag its own last status counts
(:func:`~swarm_topo_ros.bag.coverage.bag_shortfall`).  A short bag is not
something ``bag-repair`` can fix: the tags were never written.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..defaults import ROS
from ..timebase import ns_to_seconds, stamp_to_seconds
from .bag import Bag
from .coverage import bag_shortfall
from .decode import read_events, read_statuses, read_tags
from .open import open_bag
from .types import STATUS_TYPE, TAG_TYPE

__all__ = ["bag_info", "format_info"]


def bag_info(bag: Bag | str | Path) -> dict:
    """Topics, types, counts, duration (JSON-native), like ``ros2 bag info``; adds tag/status facts.

    Keys: ``path``, ``files``, ``size_bytes``, ``complete``, ``intact`` (the files: ``Bag.complete``),
    ``tags_missing`` (tags the last status counts and the bag lacks; None without a status), ``problems``,
    ``message_count``,
    ``start_ns``/``end_ns`` (log time, ns), ``duration_s``, ``ros_distro``, ``topics`` (list of dicts);
    ``tags`` (``count``, ``sim_start_s``, ``sim_end_s``, ``events``) if there are tags, ``last_status``
    (``stamp_s``, ``tags_published``, ``n_agents``) if there are statuses.
    """
    bag = bag if isinstance(bag, Bag) else open_bag(bag)
    info = {
        "path": str(bag.path),
        "files": [str(f.name) for f in bag.storage_files],
        "size_bytes": int(sum(f.stat().st_size for f in bag.storage_files if f.exists())),
        "complete": bag.complete,
        "intact": bag.complete,
        "tags_missing": None,
        "problems": list(bag.problems),
        "message_count": bag.message_count,
        "start_ns": bag.start_ns,
        "end_ns": bag.end_ns,
        "duration_s": bag.duration_s,
        "ros_distro": (bag.metadata or {}).get("rosbag2_bagfile_information", {}).get("ros_distro"),
        "topics": [{"name": t.name, "type": t.type, "count": t.count, "type_hash": t.type_hash,
                    "serialization_format": t.serialization_format}
                   for t in sorted(bag.topics.values(), key=lambda t: t.name)],
    }
    tags = [bag.topics[t] for t in bag.tag_topics]  # /encounter_tags, or every shard of a sharded run
    t_ns = np.zeros(0, dtype=np.int64)
    if tags and all(t.type == TAG_TYPE for t in tags) and sum(t.count for t in tags):
        t_ns, _i, _j = read_tags(bag)
        info["tags"] = {"count": int(t_ns.size), "sim_start_s": ns_to_seconds(int(t_ns.min())),
                        "sim_end_s": ns_to_seconds(int(t_ns.max())), "events": len(read_events(bag)),
                        "topics": [t.name for t in tags]}
    st = bag.topics.get(ROS.status_topic)
    statuses = read_statuses(bag) if st is not None and st.type == STATUS_TYPE and st.count else []
    if statuses:
        last = max(statuses, key=lambda m: (m.stamp.sec, m.stamp.nanosec))
        info["last_status"] = {"stamp_s": stamp_to_seconds(last.stamp.sec, last.stamp.nanosec),
                               "tags_published": int(last.tags_published), "n_agents": int(last.n_agents)}
    short = bag_shortfall(bag, t_ns, statuses)
    if short is not None:
        info["tags_missing"] = short.missing
        if short.missing:
            info["complete"] = False
            info["problems"].append(short.describe())
    return info


def format_info(info: dict) -> str:
    """``bag_info`` as text in the layout of ``ros2 bag info``."""
    lines = [
        f"Files:             {', '.join(info['files'])}",
        f"Bag size:          {info['size_bytes'] / 1024:.1f} KiB",
        "Storage id:        mcap" if all(f.endswith(".mcap") for f in info["files"]) else "Storage id:        ?",
        f"ROS distro:        {info.get('ros_distro') or '?'}",
        f"Duration:          {info['duration_s']:.9f}s",
        f"Start:             {info['start_ns']} ns",
        f"End:               {info['end_ns']} ns",
        f"Messages:          {info['message_count']}",
        "Topic information:",
    ]
    w = max((len(t["name"]) for t in info["topics"]), default=0)
    for t in info["topics"]:
        lines.append(f"    Topic: {t['name']:<{w}} | Type: {t['type']} | Count: {t['count']} | "
                     f"Serialization Format: {t['serialization_format']}")
    if "tags" in info:
        tg = info["tags"]
        lines.append(f"Encounter tags:    {tg['count']} tags -> {tg['events']} events, sim time "
                     f"{tg['sim_start_s']:.3f} .. {tg['sim_end_s']:.3f} s")
    if "last_status" in info:
        ls = info["last_status"]
        lines.append(f"Last status:       sim t {ls['stamp_s']:.3f} s, tags_published {ls['tags_published']}, "
                     f"{ls['n_agents']} agents")
    lines.append("Complete:          " + ("yes" if info["complete"] else "NO"))
    for p in info["problems"]:
        lines.append(f"  problem: {p}")
    if not info.get("intact", info["complete"]):
        lines.append(f"  fix: swarm-topo bag-repair {info['path']}")
    return "\n".join(lines)
