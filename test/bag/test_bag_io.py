"""rosbag2 bags without DDS: format fields, definitions and hashes, readers agreeing, events, errors, repair."""
from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

pytest.importorskip("swarm_topo_msgs.msg")
import dataclasses

from builtin_interfaces.msg import Time
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock

from swarm_topo_msgs.msg import ControllerPhase, EncounterTag, SwarmStatus
from swarm_topo_ros.bag import (
    BagError,
    BagTopicError,
    BagWriteError,
    BagWriter,
    bag_info,
    open_bag,
    read_events,
    read_phases,
    read_statuses,
    read_tags,
    repair_bag,
)
from swarm_topo_ros.bag.types import (
    BARCODE_TYPE,
    CLOCK_TYPE,
    PHASE_TYPE,
    STATUS_TYPE,
    TAG_TYPE,
    message_definition,
    msg_share_dir,
    type_hash,
    typestore,
)
from swarm_topo_ros.defaults import TOPOLOGY
from swarm_topo_ros.events import Events
from swarm_topo_ros.sim.arena import load_arena
from swarm_topo_ros.sim.run import simulate
from swarm_topo_ros.topology.pipeline import estimate

T0 = 1_700_000_000_000_000_000  # a wall-clock log time, ns
MSG_TYPES = {TAG_TYPE: EncounterTag, STATUS_TYPE: SwarmStatus, PHASE_TYPE: ControllerPhase, CLOCK_TYPE: Clock}


def tag(t_ns: int, i: int, j: int) -> EncounterTag:
    return EncounterTag(stamp=Time(sec=t_ns // 10**9, nanosec=t_ns % 10**9), observer=i, observed=j)


def write_bag(path: Path, messages, close: bool = True) -> BagWriter:
    """messages: (topic, type, log_ns, rclpy message)."""
    w = BagWriter(path).open()
    for topic, typ, log_ns, msg in messages:
        if not w.has_topic(topic):
            w.add_topic(topic, typ)
        w.write(topic, log_ns, serialize_message(msg))
    if close:
        w.close()
    return w


@pytest.fixture(scope="module")
def sim_events() -> Events:
    return simulate(load_arena("d2"), 40, 40.0, "WF", seed=3).events


def tags_of(events: Events) -> list[tuple[int, int, int]]:
    """Both tags of each event, as the biobots publish them."""
    out = []
    for t, a, b in zip(events.t.tolist(), events.a.tolist(), events.b.tolist()):
        t_ns = int(round(t * 1e9))
        out += [(t_ns, a, b), (t_ns, b, a)]
    return out


# ------------------------------------------------------------------ types
def test_definitions_and_hashes_match_rosidl_and_rosbags():
    share = msg_share_dir("swarm_topo_msgs")
    for typ in (TAG_TYPE, STATUS_TYPE, PHASE_TYPE, BARCODE_TYPE):
        name = typ.rsplit("/", 1)[1]
        rosidl = json.loads((share / f"{name}.json").read_text())["type_hashes"][0]["hash_string"]
        assert type_hash(typ) == rosidl == typestore().hash_rihs01(typ)
        text = message_definition(typ)
        assert text.startswith((share / f"{name}.msg").read_text())  # verbatim, comments included
    bar = message_definition(BARCODE_TYPE)
    delim = "\n" + "=" * 80 + "\nMSG: "
    assert [s.split("\n", 1)[0] for s in bar.split(delim)[1:]] == [
        "std_msgs/Header", "builtin_interfaces/Time", "swarm_topo_msgs/PersistenceInterval"]
    assert type_hash(CLOCK_TYPE).startswith("RIHS01_") and len(type_hash(CLOCK_TYPE)) == 7 + 64


# -------------------------------------------------------------- write/read
def test_roundtrip_metadata_and_both_readers(tmp_path, sim_events):
    bag = tmp_path / "run"
    published = tags_of(sim_events)
    msgs = [("/encounter_tags", TAG_TYPE, T0 + k, tag(*x)) for k, x in enumerate(published)]
    status = SwarmStatus(stamp=Time(sec=40), tags_published=len(published), n_agents=40, hold_until=math.inf)
    phase = ControllerPhase(index=1, name="II", motion="WF", tau_exit=math.inf, t_start=10.0, t_end=math.inf)
    msgs += [("/swarm/status", STATUS_TYPE, T0 + 10**6, status), ("/controller/phase", PHASE_TYPE, T0 + 5, phase),
             ("/clock", CLOCK_TYPE, T0 + 10**6 + 1, Clock(clock=Time(sec=40)))]
    write_bag(bag, msgs)

    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["version"] == 9 and meta["storage_identifier"] == "mcap" and meta["ros_distro"] == "jazzy"
    assert meta["relative_file_paths"] == ["run.mcap"] and meta["files"][0]["path"] == "run.mcap"
    assert meta["message_count"] == len(msgs) == meta["files"][0]["message_count"]
    assert meta["starting_time"]["nanoseconds_since_epoch"] == T0
    assert meta["duration"]["nanoseconds"] == 10**6 + 1
    by_name = {t["topic_metadata"]["name"]: t for t in meta["topics_with_message_count"]}
    assert by_name["/encounter_tags"]["message_count"] == len(published)
    for t in by_name.values():
        tm = t["topic_metadata"]
        assert tm["serialization_format"] == "cdr" and tm["type_description_hash"] == type_hash(tm["type"])

    # rosbags: the stock reader, its typestore from the bag's own definitions, and rclpy agree
    from rosbags.highlevel import AnyReader
    from rosbags.rosbag2 import Reader

    with Reader(bag) as r:
        assert {c.topic: c.msgcount for c in r.connections}["/encounter_tags"] == len(published)
        got = []
        for conn, _ts, raw in r.messages():
            ros = deserialize_message(bytes(raw), MSG_TYPES[conn.msgtype])
            if conn.topic == "/encounter_tags":
                got.append((ros.stamp.sec * 10**9 + ros.stamp.nanosec, ros.observer, ros.observed))
            elif conn.topic == "/controller/phase":
                assert ros == phase
            elif conn.topic == "/swarm/status":
                assert ros == status
    assert got == published
    with AnyReader([bag]) as r:  # types learnt from the bag's message definitions only
        m = [r.deserialize(raw, c.msgtype) for c, _ts, raw in r.messages() if c.topic == "/encounter_tags"]
    assert [(x.stamp.sec * 10**9 + x.stamp.nanosec, x.observer, x.observed) for x in m] == published

    b = open_bag(bag)
    assert b.complete and b.problems == []
    t_ns, i, j = read_tags(b)
    assert list(zip(t_ns.tolist(), i.tolist(), j.tolist())) == published
    ev = read_events(b)
    assert np.array_equal(ev.t, sim_events.canonical().t) and np.array_equal(ev.a, sim_events.canonical().a)
    assert read_statuses(b)[0].tags_published == len(published)
    assert read_phases(b)[0].name == "II"
    info = bag_info(b)
    assert info["tags"]["count"] == len(published) and info["last_status"]["tags_published"] == len(published)


def test_slow_decoder_agrees_with_the_vectorised_one(tmp_path, monkeypatch):
    bag = tmp_path / "b"
    write_bag(bag, [("/encounter_tags", TAG_TYPE, T0 + k, tag(10**9 * k + 7, k % 5, 9)) for k in range(50)])
    fast = read_tags(bag)
    import swarm_topo_ros.bag.decode as reader

    monkeypatch.setattr(reader, "_tags_fast", lambda datas: None)
    slow = read_tags(bag)
    assert all(np.array_equal(a, b) for a, b in zip(fast, slow))
    assert fast[0][3] == 3 * 10**9 + 7


def test_duplicates_and_reordering_give_the_clean_result(tmp_path, sim_events):
    clean = tmp_path / "clean"
    messy = tmp_path / "messy"
    published = tags_of(sim_events)
    write_bag(clean, [("/encounter_tags", TAG_TYPE, T0 + k, tag(*x)) for k, x in enumerate(published)])
    rng = np.random.default_rng(0)
    dup = published + [published[k] for k in rng.choice(len(published), 300)]
    order = rng.permutation(len(dup))
    noise = [("/clock", CLOCK_TYPE, T0 + 2 * k + 1, Clock(clock=Time(sec=k))) for k in range(100)]
    write_bag(messy, noise + [("/encounter_tags", TAG_TYPE, T0 + 2 * n, tag(*dup[k])) for n, k in enumerate(order)])
    a, b = read_events(clean), read_events(messy)
    assert len(a) == len(sim_events.canonical()) and len(read_tags(messy)[0]) == len(dup)
    assert np.array_equal(a.t, b.t) and np.array_equal(a.a, b.a) and np.array_equal(a.b, b.b)
    p = dataclasses.replace(TOPOLOGY, n_events=400, n_landmarks=30, window=None)
    ea, eb = estimate(a, p, t_end=40.0, seed=1), estimate(b, p, t_end=40.0, seed=1)
    assert ea.betti == eb.betti
    assert np.array_equal(ea.barcode.h1, eb.barcode.h1) and np.array_equal(ea.barcode.h0, eb.barcode.h0)


def test_missing_topic_and_wrong_type_are_named(tmp_path):
    bag = tmp_path / "no_tags"
    write_bag(bag, [("/clock", CLOCK_TYPE, T0, Clock(clock=Time(sec=1)))])
    with pytest.raises(BagTopicError) as exc:
        read_events(bag)
    msg = str(exc.value)
    assert "no topic /encounter_tags" in msg and TAG_TYPE in msg and "/clock (rosgraph_msgs/msg/Clock, 1 messages)" in msg
    wrong = tmp_path / "wrong"
    write_bag(wrong, [("/encounter_tags", CLOCK_TYPE, T0, Clock(clock=Time(sec=1)))])
    with pytest.raises(BagTopicError, match="has type rosgraph_msgs/msg/Clock, expected swarm_topo_msgs/msg/Encou"):
        read_events(wrong)
    with pytest.raises(BagError, match="no such bag directory"):
        open_bag(tmp_path / "nothing")
    (tmp_path / "empty").mkdir()
    with pytest.raises(BagError, match="metadata.yaml is missing.*no .mcap file"):
        open_bag(tmp_path / "empty")
    with pytest.raises(BagWriteError, match="exists already"):
        BagWriter(bag)


def _cut_bag(path: Path, n: int, flush_at: int) -> list[tuple[int, int, int]]:
    """A bag whose writer process dies (os._exit, no close) after n tags, flushed once after flush_at."""
    code = f"""
import os, sys
from rclpy.serialization import serialize_message
from swarm_topo_msgs.msg import EncounterTag
from builtin_interfaces.msg import Time
from swarm_topo_ros.bag import BagWriter, TAG_TYPE
w = BagWriter({str(path)!r}).open()
w.add_topic('/encounter_tags', TAG_TYPE)
for k in range({n}):
    w.write('/encounter_tags', {T0} + k, serialize_message(EncounterTag(stamp=Time(sec=k), observer=k % 3, observed=3)))
    if k + 1 == {flush_at}:
        w.flush()
os._exit(0)
"""
    subprocess.run([sys.executable, "-c", code], check=True, env={**os.environ, "ROS_LOG_DIR": str(path.parent)})
    return [(k * 10**9, k % 3, 3) for k in range(flush_at)]


def test_killed_writer_bag_is_readable_and_repairable(tmp_path):
    bag = tmp_path / "killed"
    flushed = _cut_bag(bag, 5000, 3000)
    assert not (bag / "metadata.yaml").exists()
    b = open_bag(bag)
    assert not b.complete and any("metadata.yaml is missing" in p for p in b.problems)
    t_ns, i, j = read_tags(b)  # readable as far as it was flushed
    assert list(zip(t_ns.tolist(), i.tolist(), j.tolist())) == flushed
    from rosbags.rosbag2 import Reader

    with pytest.raises(Exception):  # noqa: B017 (the error class differs between rosbags releases)
        Reader(bag).open()
    out = subprocess.run([sys.executable, "-m", "swarm_topo_ros.cli", "bag-repair", str(bag)], capture_output=True,
                         text=True, env={**os.environ, "ROS_LOG_DIR": str(tmp_path)})
    assert out.returncode == 0, out.stderr
    assert "rewrite" in out.stdout and "3000" in out.stdout
    assert (bag / "killed.mcap.cut").exists()
    with Reader(bag) as r:
        assert r.message_count == 3000
        assert [c.digest for c in r.connections] == [type_hash(TAG_TYPE)]
    b = open_bag(bag)
    assert b.complete and list(zip(*[x.tolist() for x in read_tags(b)])) == flushed
    assert repair_bag(bag)["action"] == "none"


def test_stale_metadata_is_detected_and_rebuilt(tmp_path):
    bag = tmp_path / "stale"
    write_bag(bag, [("/encounter_tags", TAG_TYPE, T0 + k, tag(k, 1, 2)) for k in range(20)])
    meta_path = bag / "metadata.yaml"
    good = yaml.safe_load(meta_path.read_text())
    stale = yaml.safe_load(meta_path.read_text())
    stale["rosbag2_bagfile_information"]["message_count"] = 5
    stale["rosbag2_bagfile_information"]["topics_with_message_count"][0]["message_count"] = 5
    meta_path.write_text(yaml.safe_dump(stale))
    b = open_bag(bag)
    assert not b.complete and "stale" in b.problems[0] and b.topics["/encounter_tags"].count == 20
    rep = repair_bag(bag)
    assert rep["action"] == "metadata"
    assert yaml.safe_load(meta_path.read_text()) == good
    assert open_bag(bag).complete


def test_a_tag_recorded_before_the_mac_existed_reads_as_an_unauthenticated_tag():
    """Bags recorded before EncounterTag.mac (20-byte tags) still replay and preload: 16 zero bytes appended."""
    from rclpy.serialization import deserialize_message, serialize_message

    from swarm_topo_msgs.msg import EncounterTag
    from swarm_topo_ros.protocol.tag_cdr import current_tag_cdr

    new = serialize_message(tag(12_500_000_000, 3, 7))
    old = new[:20]  # the layout before the mac: header, stamp, observer, observed
    assert len(new) == 36 and current_tag_cdr(new) == new and current_tag_cdr(old) == new
    back = deserialize_message(current_tag_cdr(old), EncounterTag)
    assert (back.stamp.sec, back.stamp.nanosec, back.observer, back.observed) == (12, 500_000_000, 3, 7)
    assert not back.mac.any()
