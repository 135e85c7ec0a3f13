"""Reading rosbag2 directories: topics, messages, encounter events; repair of a killed recorder's bag.

:func:`open_bag` reads a bag directory (or its ``.mcap`` file):

- a complete bag (valid ``metadata.yaml``, closed MCAP or sqlite3) is read
  with ``rosbags.rosbag2.Reader`` - the same checks a stock reader makes;
- otherwise (``metadata.yaml`` missing or not matching the file, an MCAP
  without summary/footer: the recorder was killed) the MCAP is scanned
  linearly (:mod:`.mcap_scan`) as far as it is intact, and
  :attr:`Bag.problems` says so; ``swarm-topo bag-repair BAG``
  (:func:`repair_bag`) then rewrites it as a complete bag.

:func:`read_tags` / :func:`read_events` extract the encounter tags of topic
``/encounter_tags`` (type ``swarm_topo_msgs/msg/EncounterTag``), whatever the
other topics, the order of the messages, or duplicates (events are
canonical: two tags of an encounter, or the same tag recorded twice, are one
event).  A bag without that topic, or with another type on it, raises
:class:`BagTopicError` naming what is missing and listing what the bag has.
"""
from __future__ import annotations

import os
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterator, Sequence

import numpy as np
import yaml

from ..defaults import ROS
from ..events import Events
from .mcap_scan import McapScanError, scan
from .types import PHASE_TYPE, STATUS_TYPE, TAG_TYPE, typestore
from .writer import BagWriter, build_metadata, write_metadata

__all__ = ["Bag", "BagTopic", "BagError", "BagTopicError", "open_bag", "read_tags", "read_events",
           "read_statuses", "read_phases", "deserialize", "repair_bag", "bag_info", "format_info",
           "NS_PER_S"]

NS_PER_S = 1_000_000_000
STATUS_TOPIC = "/swarm/status"
CLOCK_TOPIC = "/clock"


class BagError(ValueError):
    """The path is not a readable bag (names the path and the cause)."""


class BagTopicError(BagError):
    """A topic the caller needs is not in the bag, or has another type."""


@dataclass(frozen=True)
class BagTopic:
    name: str
    type: str
    count: int
    type_hash: str = ""
    serialization_format: str = "cdr"
    offered_qos_profiles: tuple = ()


@dataclass
class Bag:
    """A bag opened for reading.

    Attributes:
        path: the bag directory.
        storage_files: the storage files read (``.mcap`` / ``.db3``).
        topics: name -> :class:`BagTopic` (with the message counts actually found).
        message_count: messages found.
        start_ns, end_ns: first and last log time found, ns (0 if empty).
        complete: True if the bag is closed and its metadata.yaml matches it.
        problems: why it is not complete (missing/stale metadata.yaml, cut-off MCAP).
        metadata: the parsed metadata.yaml (None if missing or unreadable).
    """

    path: Path
    storage_files: list[Path]
    topics: dict[str, BagTopic]
    message_count: int
    start_ns: int
    end_ns: int
    complete: bool
    problems: list[str] = field(default_factory=list)
    metadata: dict | None = None
    _messages: list | None = field(default=None, repr=False)  # scanned: (log_ns, topic, data) by log time
    _scans: list = field(default_factory=list, repr=False)

    @property
    def duration_s(self) -> float:
        return (self.end_ns - self.start_ns) / NS_PER_S if self.message_count else 0.0

    @property
    def truncated(self) -> bool:
        """True if a storage file is cut off (its writer was killed): messages after the cut are lost."""
        return any(not s.complete for s in self._scans)

    def messages(self, topics: Sequence[str] | None = None) -> Iterator[tuple[str, int, bytes]]:
        """``(topic, log_time_ns, cdr_bytes)`` in log-time order (only ``topics`` if given)."""
        want = None if topics is None else set(topics)
        if self._messages is not None:
            for log_ns, topic, data in self._messages:
                if want is None or topic in want:
                    yield topic, log_ns, data
            return
        from rosbags.rosbag2 import Reader

        with Reader(self.path) as reader:
            conns = [c for c in reader.connections if want is None or c.topic in want]
            if not conns:
                return
            for conn, ts, raw in reader.messages(connections=conns):
                yield conn.topic, int(ts), bytes(raw)

    def require(self, topic: str, msgtype: str) -> BagTopic:
        """The topic, or :class:`BagTopicError` naming what is missing and what the bag has."""
        have = self.topics.get(topic)
        if have is None:
            raise BagTopicError(f"{self.path}: no topic {topic} (type {msgtype}) in the bag; it has "
                                f"{_topic_list(self)}")
        if have.type != msgtype:
            raise BagTopicError(f"{self.path}: topic {topic} has type {have.type}, expected {msgtype}; the "
                                f"bag has {_topic_list(self)}")
        return have


def _topic_list(bag: Bag) -> str:
    if not bag.topics:
        return "no topics at all"
    return ", ".join(f"{t.name} ({t.type}, {t.count} messages)" for t in sorted(bag.topics.values(),
                                                                               key=lambda t: t.name))


def _load_metadata(bag_dir: Path) -> tuple[dict | None, str | None]:
    path = bag_dir / "metadata.yaml"
    if not path.is_file():
        return None, "metadata.yaml is missing (the recorder did not close the bag)"
    try:
        doc = yaml.safe_load(path.read_text())
        info = doc["rosbag2_bagfile_information"]
        _ = info["relative_file_paths"], info["topics_with_message_count"], info["message_count"]
        return doc, None
    except Exception as exc:  # noqa: BLE001 - any malformed yaml is the same problem
        return None, f"metadata.yaml is unreadable ({exc.__class__.__name__}: {exc})"


def _resolve(path: str | Path) -> Path:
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

    An MCAP bag is always scanned (the counts are the file's, never only
    what metadata.yaml claims) and also opened with ``rosbags.rosbag2.Reader``;
    it is :attr:`Bag.complete` only if that reader accepts it and
    metadata.yaml agrees with the file on every topic's count.

    Raises:
        BagError: no such directory, no storage file, or a file that is not a bag.
    """
    bag_dir = _resolve(path)
    meta, meta_problem = _load_metadata(bag_dir)
    if not list(bag_dir.glob("*.mcap")) and meta_problem is None:
        _check_storage_files(bag_dir, meta)
        try:
            return _open_with_rosbags(bag_dir, meta)  # e.g. sqlite3 storage
        except Exception as exc:  # noqa: BLE001 - any refusal of the stock reader, in one line
            raise BagError(f"{bag_dir}: not a readable bag: a stock reader refuses it "
                           f"({exc.__class__.__name__}: {exc})") from None
    bag = _open_by_scan(bag_dir, meta, meta_problem)
    if meta_problem is None:
        try:
            stock = _open_with_rosbags(bag_dir, meta)
        except Exception as exc:  # noqa: BLE001 - any refusal is the same problem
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


# ----------------------------------------------------------------- decoding
def deserialize(data: bytes, msgtype: str):
    """A rosbags message object (pure Python) from CDR bytes."""
    return typestore().deserialize_cdr(data, msgtype)


def _tags_fast(datas: list[bytes]) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """Vectorised decode of EncounterTag CDR (little endian, 20 bytes each); None if any differs."""
    if not datas or any(len(d) != 20 for d in datas):
        return None
    arr = np.frombuffer(b"".join(datas), dtype=np.uint8).reshape(-1, 20)
    if not np.all((arr[:, 0] == 0) & (arr[:, 1] == 1)):  # CDR_LE encapsulation header 00 01
        return None
    words = arr[:, 4:].copy().view("<u4")  # sec (int32), nanosec, observer, observed
    sec = words[:, 0].view("<i4").astype(np.int64)
    return (sec * NS_PER_S + words[:, 1].astype(np.int64), words[:, 2].astype(np.int64),
            words[:, 3].astype(np.int64))


def read_tags(bag: Bag | str | Path, topic: str = ROS.tag_topic) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every tag of ``topic`` as ``(t_ns, observer, observed)`` int64 arrays, in log-time order (raw: duplicates kept)."""
    bag = bag if isinstance(bag, Bag) else open_bag(bag)
    bag.require(topic, TAG_TYPE)
    datas = [d for _t, _ts, d in bag.messages([topic])]
    fast = _tags_fast(datas)
    if fast is not None or not datas:
        return fast if fast is not None else tuple(np.zeros(0, dtype=np.int64) for _ in range(3))
    rows = np.empty((len(datas), 3), dtype=np.int64)
    for k, d in enumerate(datas):
        m = deserialize(d, TAG_TYPE)
        rows[k] = (int(m.stamp.sec) * NS_PER_S + int(m.stamp.nanosec), m.observer, m.observed)
    return rows[:, 0].copy(), rows[:, 1].copy(), rows[:, 2].copy()


def read_events(bag: Bag | str | Path, topic: str = ROS.tag_topic) -> Events:
    """Canonical :class:`Events` (sorted, deduplicated, ``a < b``) of the bag's encounter tags (t in s).

    Tags with observer == observed (malformed) are left out, as the base station drops them.
    """
    t_ns, i, j = read_tags(bag, topic)
    ok = i != j
    t = np.round(t_ns[ok].astype(np.int64) / NS_PER_S, 9)
    return Events.from_arrays(t, i[ok], j[ok]).canonical()


def read_statuses(bag: Bag | str | Path, topic: str = STATUS_TOPIC) -> list:
    """The SwarmStatus messages (rosbags objects) in log-time order; [] if the topic is absent."""
    bag = bag if isinstance(bag, Bag) else open_bag(bag)
    if topic not in bag.topics:
        return []
    bag.require(topic, STATUS_TYPE)
    return [deserialize(d, STATUS_TYPE) for _t, _ts, d in bag.messages([topic])]


def read_phases(bag: Bag | str | Path, topic: str = ROS.phase_topic) -> list:
    """The ControllerPhase messages (rosbags objects) in log-time order; [] if the topic is absent."""
    bag = bag if isinstance(bag, Bag) else open_bag(bag)
    if topic not in bag.topics:
        return []
    bag.require(topic, PHASE_TYPE)
    return [deserialize(d, PHASE_TYPE) for _t, _ts, d in bag.messages([topic])]


# --------------------------------------------------------------------- info
def bag_info(bag: Bag | str | Path) -> dict:
    """Topics, types, counts, duration (JSON-native), like ``ros2 bag info``; adds tag/status facts."""
    bag = bag if isinstance(bag, Bag) else open_bag(bag)
    info = {
        "path": str(bag.path),
        "files": [str(f.name) for f in bag.storage_files],
        "size_bytes": int(sum(f.stat().st_size for f in bag.storage_files if f.exists())),
        "complete": bag.complete,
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
    tag = bag.topics.get(ROS.tag_topic)
    if tag is not None and tag.type == TAG_TYPE and tag.count:
        t_ns, _i, _j = read_tags(bag)
        info["tags"] = {"count": int(t_ns.size), "sim_start_s": float(t_ns.min()) / NS_PER_S,
                        "sim_end_s": float(t_ns.max()) / NS_PER_S, "events": len(read_events(bag))}
    st = bag.topics.get(STATUS_TOPIC)
    if st is not None and st.type == STATUS_TYPE and st.count:
        last = max(read_statuses(bag), key=lambda m: (m.stamp.sec, m.stamp.nanosec))
        info["last_status"] = {"stamp_s": last.stamp.sec + last.stamp.nanosec / NS_PER_S,
                               "tags_published": int(last.tags_published), "n_agents": int(last.n_agents)}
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
    if not info["complete"]:
        lines.append(f"  fix: swarm-topo bag-repair {info['path']}")
    return "\n".join(lines)


# ------------------------------------------------------------------- repair
def _hash_from_schema(typ: str, schema_text: str) -> str:
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    try:
        return typestore().hash_rihs01(typ)
    except Exception:  # noqa: BLE001 - an unknown type: learn it from the bag's own definition
        store = get_typestore(Stores.ROS2_JAZZY)
        store.register(get_types_from_msg(schema_text, typ))
        return store.hash_rihs01(typ)


def repair_bag(path: str | Path) -> dict:
    """Make the bag at ``path`` complete again; returns a report (JSON-native).

    - complete bag: nothing to do (``action = "none"``);
    - intact, closed MCAP but missing/stale ``metadata.yaml``: the metadata
      is rebuilt from the MCAP (``action = "metadata"``);
    - MCAP cut off (recorder killed): every intact message is rewritten into
      a new, closed MCAP of the same name, the cut-off file is kept beside it
      as ``NAME.mcap.cut``, and ``metadata.yaml`` is written
      (``action = "rewrite"``).  Message order, log times, schemas, hashes
      and QoS profiles are kept.
    """
    bag_dir = _resolve(path)
    bag = open_bag(bag_dir)
    if bag.complete:
        return {"path": str(bag_dir), "action": "none", "message_count": bag.message_count, "problems": []}
    problems = list(bag.problems)
    if len(bag._scans) != 1:
        raise BagError(f"{bag_dir}: repair handles one .mcap file per bag, found {len(bag._scans)}")
    s = bag._scans[0]
    src = s.path
    channels = sorted(s.channels.values(), key=lambda c: c.id)

    def topic_entry(ch) -> dict:
        schema = s.schemas.get(ch.schema_id)
        typ = schema.name if schema else "?"
        h = ch.metadata.get("topic_type_hash") or _hash_from_schema(typ, schema.data.decode() if schema else "")
        qos_text = ch.metadata.get("offered_qos_profiles", "")
        return {"name": ch.topic, "type": typ, "type_description_hash": h,
                "serialization_format": ch.message_encoding, "qos_text": qos_text,
                "msgdef": schema.data.decode() if schema else "", "message_count": bag.topics[ch.topic].count}

    entries = [topic_entry(ch) for ch in channels]
    custom = dict(((bag.metadata or {}).get("rosbag2_bagfile_information", {}) or {}).get("custom_data") or {})
    if s.complete and s.has_footer:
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
