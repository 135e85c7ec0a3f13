"""Repair of a bag left by a killed recorder: a closed MCAP and a ``metadata.yaml`` again (pure, no rclpy).

:func:`repair_bag` works from the linear scan of the bag's one ``.mcap``
file (:mod:`.mcap_scan`, via :func:`~swarm_topo_ros.bag.open.open_bag`):
message order, log times (ns), schemas, RIHS01 hashes and QoS profiles are
kept as they are in the file.
"""
from __future__ import annotations

import os
import shutil
from pathlib import Path

from .bag import BagError
from .mcap_scan import McapChannel, McapScan
from .open import open_bag, resolve_bag_dir
from .types import typestore
from .writer import BagWriter, build_metadata, write_metadata

__all__ = ["repair_bag"]


def _hash_from_schema(typ: str, schema_text: str) -> str:
    """RIHS01 hash of ``typ``: the installed definition's, else learnt from the bag's own schema text."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    try:
        return typestore().hash_rihs01(typ)
    except Exception:
        store = get_typestore(Stores.ROS2_JAZZY)
        store.register(get_types_from_msg(schema_text, typ))
        return store.hash_rihs01(typ)


def _topic_entry(s: McapScan, ch: McapChannel, count: int) -> dict:
    """What the writer / metadata.yaml need of one channel: name, type, hash, format, QoS text, definition."""
    schema = s.schemas.get(ch.schema_id)
    typ = schema.name if schema else "?"
    h = ch.metadata.get("topic_type_hash") or _hash_from_schema(typ, schema.data.decode() if schema else "")
    return {"name": ch.topic, "type": typ, "type_description_hash": h,
            "serialization_format": ch.message_encoding, "qos_text": ch.metadata.get("offered_qos_profiles", ""),
            "msgdef": schema.data.decode() if schema else "", "message_count": count}


def repair_bag(path: str | Path) -> dict:
    """Make the bag at ``path`` complete again; returns a report (JSON-native).

    - complete bag: nothing to do (``action = "none"``);
    - intact, closed MCAP but missing/stale ``metadata.yaml``: the metadata
      is rebuilt from the MCAP (``action = "metadata"``);
    - MCAP cut off (recorder killed), or with a chunk or data section that fails
      its checksum: every intact message (those of good chunks) is rewritten into
      a new, closed MCAP of the same name, the cut-off file is kept beside it
      as ``NAME.mcap.cut``, and ``metadata.yaml`` is written
      (``action = "rewrite"``).  Message order, log times, schemas, hashes
      and QoS profiles are kept.

    Report keys: ``path``, ``action``, ``message_count``, ``problems`` (what was wrong), and after a
    repair ``topics`` (name -> messages).

    Raises:
        BagError: not a bag, more than one ``.mcap`` file, or the repaired bag is still incomplete.
    """
    bag_dir = resolve_bag_dir(path)
    bag = open_bag(bag_dir)
    if bag.complete:
        return {"path": str(bag_dir), "action": "none", "message_count": bag.message_count, "problems": []}
    problems = list(bag.problems)
    if len(bag.scans) != 1:
        raise BagError(f"{bag_dir}: repair handles one .mcap file per bag, found {len(bag.scans)}")
    s = bag.scans[0]
    src = s.path
    channels = sorted(s.channels.values(), key=lambda c: c.id)
    entries = [_topic_entry(s, ch, bag.topics[ch.topic].count) for ch in channels]
    custom = dict(((bag.metadata or {}).get("rosbag2_bagfile_information", {}) or {}).get("custom_data") or {})
    if s.complete and s.has_footer and not s.damaged:
        from rosbags.rosbag2.metadata import dump_qos_v9, parse_qos

        topics = [{**e, "offered_qos_profiles": [dict(d) for d in dump_qos_v9(parse_qos(e["qos_text"]))]}
                  for e in entries]
        meta = build_metadata(storage_file=src.name, topics=topics, start_ns=bag.start_ns, end_ns=bag.end_ns,
                              custom_data=custom)
        write_metadata(bag_dir, meta)
        action = "metadata"
    else:
        from rosbags.rosbag2.metadata import parse_qos

        tmp_dir = bag_dir.parent / f".{bag_dir.name}.repair-{os.getpid()}"
        if tmp_dir.exists():
            shutil.rmtree(tmp_dir)
        custom["swarm_topo.repaired"] = f"{len(problems)} problem(s): " + "; ".join(problems)
        w = BagWriter(tmp_dir, custom_data=custom).open()
        for e in entries:
            w.add_topic(e["name"], e["type"], offered_qos=parse_qos(e["qos_text"]), msgdef=e["msgdef"],
                        rihs01=e["type_description_hash"], serialization_format=e["serialization_format"])
        for topic, log_ns, data in bag.messages():
            w.write(topic, log_ns, data)
        w.close()
        new_file = w.storage_file
        cut = src.with_name(src.name + ".cut")
        os.replace(src, cut)
        os.replace(new_file, src)
        meta = w.metadata()
        meta["rosbag2_bagfile_information"]["relative_file_paths"] = [src.name]
        meta["rosbag2_bagfile_information"]["files"][0]["path"] = src.name
        write_metadata(bag_dir, meta)
        shutil.rmtree(tmp_dir)
        action = "rewrite"
    check = open_bag(bag_dir)
    if not check.complete:
        raise BagError(f"{bag_dir}: repair did not give a complete bag: {'; '.join(check.problems)}")
    return {"path": str(bag_dir), "action": action, "message_count": check.message_count,
            "topics": {t.name: t.count for t in check.topics.values()}, "problems": problems}
