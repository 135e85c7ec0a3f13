"""Small tag-and-status bags written with the repository's BagWriter and rosbags' serializer (no rclpy).

:func:`write_tag_bag`: ``steps`` steps of 0.1 s sim time, two tags (one encounter) per step and a
``/swarm/status`` after them counting every tag published; only the tags of the first ``keep`` steps are
written (``keep < steps``: a short bag, as a recorder that lost tags leaves it).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from swarm_topo_ros.bag.decode import typestore
from swarm_topo_ros.bag.types import STATUS_TYPE, TAG_TYPE
from swarm_topo_ros.bag.writer import BagWriter
from swarm_topo_ros.defaults import ROS


def write_tag_bag(path: Path, steps: int = 30, keep: int | None = None, flush_every: int | None = None,
                  shards: int = 1) -> Path:
    """Write the bag (see the module docstring) and return ``path``; ``flush_every`` steps, close the MCAP
    chunk (one chunk per that many steps); ``shards``: each tag on its observer's shard topic
    (``protocol/tag_shards.py``)."""
    from swarm_topo_ros.protocol.tag_shards import shard_of, tag_topic, tag_topics

    ts = typestore()
    tag, status, time = (ts.types[k] for k in (TAG_TYPE, STATUS_TYPE, "builtin_interfaces/msg/Time"))
    keep = steps if keep is None else keep
    w = BagWriter(path).open()
    for t in tag_topics(shards):
        w.add_topic(t, TAG_TYPE)
    w.add_topic(ROS.status_topic, STATUS_TYPE)
    log_ns = 1_000_000_000
    for k in range(1, steps + 1):
        stamp = time(sec=k // 10, nanosec=(k % 10) * 100_000_000)
        if k <= keep:
            for a, b in ((0, k % 5 + 1), (k % 5 + 1, 0)):
                w.write(tag_topic(shard_of(a, shards), shards), log_ns,
                        ts.serialize_cdr(tag(stamp=stamp, observer=a, observed=b, mac=np.zeros(16, np.uint8)), TAG_TYPE))
                log_ns += 1000
        w.write(ROS.status_topic, log_ns, ts.serialize_cdr(
            status(stamp=stamp, tags_published=2 * k, n_agents=6, hold_until=float("inf")), STATUS_TYPE))
        log_ns += 1000
        if flush_every and k % flush_every == 0:
            w.flush()
    w.close()
    return path
