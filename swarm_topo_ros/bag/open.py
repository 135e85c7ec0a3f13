"""Opening a rosbag2 directory: which backend reads it, and whether the bag is complete (pure, no rclpy).

:func:`open_bag` reads a bag directory (or its ``.mcap`` file) into a
:class:`~swarm_topo_ros.bag.bag.Bag`:

- an MCAP bag is always scanned linearly (:mod:`.mcap_scan`: the counts are
  the file's, never only what ``metadata.yaml`` claims, and a file cut off
  by a killed recorder is read as far as it is intact); if its
  ``metadata.yaml`` is readable it is also opened with
  ``rosbags.rosbag2.Reader`` (the checks a stock reader makes), and the bag
  is complete only if that reader accepts it and the counts agree;
- a bag without ``.mcap`` file (e.g. sqlite3 storage) is read with
  ``rosbags.rosbag2.Reader`` alone.

What makes a bag incomplete is said in :attr:`Bag.problems`;
``swarm-topo bag-repair BAG`` (:func:`~swarm_topo_ros.bag.repair.repair_bag`)
rewrites it as a complete bag.  Log times are integer ns since the epoch.
"""
from __future__ import annotations

from pathlib import Path

import yaml

from .bag import Bag, BagError, BagTopic
from .mcap_scan import McapScanError, scan

__all__ = ["open_bag", "resolve_bag_dir"]


def resolve_bag_dir(path: str | Path) -> Path:
    """The bag directory of ``path`` (a bag directory, or a ``.mcap`` / ``.db3`` file in one).

    Raises:
        BagError: no such path, or a path that is neither.
    """
    p = Path(path)
    if p.is_file() and p.suffix in (".mcap", ".db3"):
        return p.parent
    if not p.exists():
        raise BagError(f"{p}: no such bag directory")
    if not p.is_dir():
        raise BagError(f"{p}: not a bag directory (expected a directory with metadata.yaml and an .mcap file)")
    return p


def open_bag(path: str | Path) -> Bag:
    """Open the bag at ``path`` (directory, or its ``.mcap`` file); see the module docstring.

    Raises:
        BagError: no such directory, no storage file, or a file that is not a bag.
    """
    bag_dir = resolve_bag_dir(path)
    meta, meta_problem = _load_metadata(bag_dir)
    if not list(bag_dir.glob("*.mcap")) and meta_problem is None:
        assert meta is not None  # no problem: the document was read
        _check_storage_files(bag_dir, meta)
        try:
            return _open_with_rosbags(bag_dir, meta)  # e.g. sqlite3 storage
        except Exception as exc:
            raise BagError(f"{bag_dir}: not a readable bag: a stock reader refuses it "
                           f"({exc.__class__.__name__}: {exc})") from None
    bag = _open_by_scan(bag_dir, meta, meta_problem)
    if meta_problem is None:
        assert meta is not None
        try:
            stock = _open_with_rosbags(bag_dir, meta)
        except Exception as exc:
            bag.problems.insert(0, f"a stock reader refuses the bag ({exc.__class__.__name__}: {exc})")
        else:
            said = {t.name: t.count for t in stock.topics.values()}
            found = {t.name: t.count for t in bag.topics.values()}
            if said != found or stock.message_count != bag.message_count:
                bag.problems.insert(0, f"metadata.yaml is stale: it says {stock.message_count} messages "
                                       f"{said}, the file holds {bag.message_count} {found}")
            else:  # counts agree: keep the QoS profiles metadata.yaml carries
                bag.topics = {k: BagTopic(v.name, v.type, v.count, v.type_hash or stock.topics[k].type_hash,
                                          v.serialization_format, stock.topics[k].offered_qos_profiles)
                              for k, v in bag.topics.items()}
    bag.complete = not bag.problems
    return bag


def _load_metadata(bag_dir: Path) -> tuple[dict | None, str | None]:
    """``(metadata.yaml document, None)``, or ``(None, why it is missing or unreadable)``."""
    path = bag_dir / "metadata.yaml"
    if not path.is_file():
        return None, "metadata.yaml is missing (the recorder did not close the bag)"
    try:
        doc = yaml.safe_load(path.read_text())
        info = doc["rosbag2_bagfile_information"]
        _ = info["relative_file_paths"], info["topics_with_message_count"], info["message_count"]
        return doc, None
    except Exception as exc:
        return None, f"metadata.yaml is unreadable ({exc.__class__.__name__}: {exc})"


def _check_storage_files(bag_dir: Path, meta: dict) -> None:
    """:class:`BagError` naming the bag and every storage file metadata.yaml lists that is not there."""
    names = [str(f) for f in meta["rosbag2_bagfile_information"]["relative_file_paths"] or []]
    holds = ", ".join(sorted(p.name for p in bag_dir.iterdir())) or "nothing"
    if not names:
        raise BagError(f"{bag_dir}: not a readable bag: metadata.yaml lists no storage file (directory holds: "
                       f"{holds})")
    missing = [n for n in names if not (bag_dir / n).is_file()]
    if missing:
        raise BagError(f"{bag_dir}: not a readable bag: storage file {', '.join(missing)} listed in metadata.yaml "
                       f"is missing (directory holds: {holds})")


def _open_with_rosbags(bag_dir: Path, meta: dict) -> Bag:
    """Backend 1: ``rosbags.rosbag2.Reader`` (needs a closed bag and a valid metadata.yaml)."""
    from rosbags.rosbag2 import Reader

    with Reader(bag_dir) as reader:
        counts = {c.topic: 0 for c in reader.connections}
        for c in reader.connections:
            counts[c.topic] += c.msgcount
        topics = {}
        for c in reader.connections:
            qos = tuple(getattr(c.ext, "offered_qos_profiles", ()) or ())
            topics[c.topic] = BagTopic(c.topic, c.msgtype, counts[c.topic], c.digest or "",
                                       getattr(c.ext, "serialization_format", "cdr"), qos)
        n = int(reader.message_count)
        start = int(reader.start_time) if n else 0
        end = int(reader.end_time) - 1 if n else 0  # rosbags reports end + 1 ns
        files = [bag_dir / f for f in meta["rosbag2_bagfile_information"]["relative_file_paths"]]
    return Bag(bag_dir, files, topics, n, start, end, True, [], meta)


def _open_by_scan(bag_dir: Path, meta: dict | None, meta_problem: str | None) -> Bag:
    """Backend 2: the linear MCAP scan of every ``.mcap`` file (messages kept in memory, by log time)."""
    files = sorted(bag_dir.glob("*.mcap"))
    if not files:
        others = sorted(p.name for p in bag_dir.iterdir()) if bag_dir.is_dir() else []
        raise BagError(f"{bag_dir}: not a readable bag: {meta_problem}, and no .mcap file to scan "
                       f"(directory holds: {', '.join(others) or 'nothing'})")
    problems = [meta_problem] if meta_problem else []
    msgs: list[tuple[int, str, bytes]] = []
    topics: dict[str, BagTopic] = {}
    counts: dict[str, int] = {}
    scans = []
    for f in files:
        try:
            s = scan(f)
        except McapScanError as exc:
            raise BagError(str(exc)) from None
        scans.append(s)
        problems += [f"{f.name}: {p}" for p in s.problems]
        if s.complete and not s.has_footer:
            problems.append(f"{f.name}: no MCAP footer")
        for ch in s.channels.values():
            schema = s.schemas.get(ch.schema_id)
            typ = schema.name if schema else "?"
            if ch.topic not in topics:
                topics[ch.topic] = BagTopic(ch.topic, typ, 0, ch.metadata.get("topic_type_hash", ""),
                                            ch.message_encoding, ())
                counts[ch.topic] = 0
        by_id = {cid: ch.topic for cid, ch in s.channels.items()}
        for m in s.messages:
            topic = by_id.get(m.channel_id)
            if topic is None:
                problems.append(f"{f.name}: message on unknown channel {m.channel_id} skipped")
                continue
            msgs.append((m.log_time, topic, m.data))
            counts[topic] += 1
    msgs.sort(key=lambda x: x[0])
    topics = {k: BagTopic(v.name, v.type, counts[k], v.type_hash, v.serialization_format, v.offered_qos_profiles)
              for k, v in topics.items()}
    start = msgs[0][0] if msgs else 0
    end = msgs[-1][0] if msgs else 0
    return Bag(bag_dir, files, topics, len(msgs), start, end, not problems, problems, meta, msgs, scans)
