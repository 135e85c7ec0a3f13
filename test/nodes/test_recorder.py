"""The recorder as a real process next to a real (in-process) emulator: SIGTERM and SIGKILL.

DDS is isolated per test (own domain id, localhost discovery, ROS_LOG_DIR in tmp).
"""
from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

pytest.importorskip("swarm_topo_msgs.msg")
from ros_support import Emulation, end_recording, next_domain_id, ros_env, set_process_env, start_recorder, stop

from swarm_topo_ros.bag import open_bag, read_statuses, read_tags
from swarm_topo_ros.bag.types import TAG_TYPE, type_hash


def record_run(tmp_path: Path, sig, *, settle: float = 1.0, **emu):
    domain = next_domain_id()
    set_process_env(tmp_path, domain)
    env = ros_env(tmp_path, domain)
    bag = tmp_path / "bag"
    rec = start_recorder(bag, env, flush_period=0.2, log=tmp_path / "recorder.log")
    em = Emulation(domain, min_tag_subscribers=1, **emu)
    try:
        assert em.run(wall_timeout=60.0), "emulator did not finish"
        time.sleep(settle)  # > flush_period: the recorder has received and flushed everything
        rc = stop(rec, sig)
    finally:
        end_recording(rec, em)
    return bag, em, rc, env


def tag_triples(bag) -> list[tuple[int, int, int]]:
    t, i, j = read_tags(bag)
    return list(zip(t.tolist(), i.tolist(), j.tolist()))


def test_sigterm_gives_a_complete_bag_with_every_published_tag(tmp_path):
    from rclpy.serialization import deserialize_message
    from rosbags.rosbag2 import Reader

    from swarm_topo_msgs.msg import EncounterTag, SwarmStatus

    bag, em, rc, _env = record_run(tmp_path, signal.SIGTERM, arena="d1", agents=30, duration=25.0, seed=4)
    assert rc == 0, (tmp_path / "recorder.log").read_text()
    assert em.tags_published > 100 and len(em.published) == em.tags_published
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    topics = {t["topic_metadata"]["name"]: t for t in meta["topics_with_message_count"]}
    tm = topics["/encounter_tags"]
    assert tm["message_count"] == em.tags_published
    assert tm["topic_metadata"]["type"] == TAG_TYPE and tm["topic_metadata"]["type_description_hash"] == type_hash(TAG_TYPE)
    qos = tm["topic_metadata"]["offered_qos_profiles"]
    assert qos and qos[0]["reliability"] == "reliable" and qos[0]["durability"] == "volatile"

    b = open_bag(bag)
    assert b.complete, b.problems
    assert sorted(tag_triples(b)) == sorted(em.published)  # exactly the tags published: none lost, none extra
    last = max(read_statuses(b), key=lambda m: (m.stamp.sec, m.stamp.nanosec))
    assert last.tags_published == em.tags_published and last.stamp.sec == 25

    # the stock reader and rclpy's deserializer see the same
    with Reader(bag) as r:
        conns = [c for c in r.connections if c.topic == "/encounter_tags"]
        ros_tags = [deserialize_message(bytes(raw), EncounterTag) for _c, _t, raw in r.messages(connections=conns)]
        st = [deserialize_message(bytes(raw), SwarmStatus) for _c, _t, raw in
              r.messages(connections=[c for c in r.connections if c.topic == "/swarm/status"])]
    assert sorted((m.stamp.sec * 10**9 + m.stamp.nanosec, m.observer, m.observed) for m in ros_tags) == sorted(em.published)
    assert max(m.tags_published for m in st) == em.tags_published


def test_sigkill_bag_is_readable_and_bag_repair_completes_it(tmp_path):
    from rosbags.rosbag2 import Reader

    bag, em, rc, env = record_run(tmp_path, signal.SIGKILL, arena="d1", agents=30, duration=20.0, seed=5)
    assert rc == -signal.SIGKILL
    assert not (bag / "metadata.yaml").exists()
    with pytest.raises(Exception):  # noqa: B017 (the error class differs between rosbags releases)
        Reader(bag).open()  # a stock reader refuses it: no metadata.yaml, MCAP without footer
    b = open_bag(bag)
    assert not b.complete and b.problems
    # flushed every 0.2 s and killed 1 s after the last tag: every tag is in the file
    assert sorted(tag_triples(b)) == sorted(em.published)
    info = subprocess.run([sys.executable, "-m", "swarm_topo_ros.cli", "bag-info", str(bag)], env=env,
                          capture_output=True, text=True)
    assert info.returncode == 1 and "Complete:          NO" in info.stdout and "bag-repair" in info.stdout
    rep = subprocess.run([sys.executable, "-m", "swarm_topo_ros.cli", "bag-repair", str(bag)], env=env,
                         capture_output=True, text=True)
    assert rep.returncode == 0, rep.stderr
    with Reader(bag) as r:
        counts = {c.topic: c.msgcount for c in r.connections}
    assert counts["/encounter_tags"] == em.tags_published
    b = open_bag(bag)
    assert b.complete and sorted(tag_triples(b)) == sorted(em.published)
    info = subprocess.run([sys.executable, "-m", "swarm_topo_ros.cli", "bag-info", str(bag)], env=env,
                          capture_output=True, text=True)
    assert info.returncode == 0 and "Complete:          yes" in info.stdout


def test_recorder_refuses_an_existing_bag(tmp_path):
    domain = next_domain_id()
    env = ros_env(tmp_path, domain)
    (tmp_path / "bag").mkdir()
    out = subprocess.run([sys.executable, "-m", "swarm_topo_ros.nodes.recorder", str(tmp_path / "bag")], env=env,
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 2 and "exists already" in out.stderr + out.stdout


def _recorder(bag: Path, env: dict, log: Path, **params) -> subprocess.Popen:
    """A recorder process with extra ``-p name:=value`` parameters."""
    cmd = [sys.executable, "-m", "swarm_topo_ros.nodes.recorder", str(bag), "--ros-args",
           "-p", "flush_period:=0.2"]
    for k, v in params.items():
        cmd += ["-p", f"{k}:={v}"]
    return subprocess.Popen(cmd, env=env, stdout=open(log, "w"), stderr=subprocess.STDOUT)


def test_ground_truth_topics_are_recorded_only_when_asked_with_their_message_definitions(tmp_path):
    """One emulator with publish_ground_truth, two recorders: with ground_truth:=true the bag holds
    /ground_truth/{poses,markers,arena} with the complete ros2msg definitions, which a decoder that knows
    no ROS types (Foxglove's mcap-ros2-support) decodes; without, the bag is what it always was."""
    from rosbags.rosbag2 import Reader

    from swarm_topo_ros.bag.decode import deserialize
    from swarm_topo_ros.bag.types import MARKERS_TYPE, POSES_TYPE, STRING_TYPE, message_definition
    from swarm_topo_ros.defaults import ROS
    from swarm_topo_ros.sim.arena import builtin_arena, load_arena_file

    mcap_ros2_decoder = pytest.importorskip("mcap_ros2.decoder")  # requirements.txt: mcap-ros2-support
    from mcap.reader import make_reader
    domain = next_domain_id()
    set_process_env(tmp_path, domain)
    env = ros_env(tmp_path, domain)
    bags = {"gt": tmp_path / "gt_bag", "plain": tmp_path / "plain_bag"}
    recs = {"gt": _recorder(bags["gt"], env, tmp_path / "gt.log", ground_truth="true"),
            "plain": _recorder(bags["plain"], env, tmp_path / "plain.log")}
    em = Emulation(domain, min_tag_subscribers=2, min_status_subscribers=2, arena="d2", agents=20, duration=5.0,
                   seed=2, publish_ground_truth=True)
    try:
        assert em.run(wall_timeout=60.0), "emulator did not finish"
        time.sleep(1.0)
        codes = {k: stop(p, signal.SIGTERM) for k, p in recs.items()}
    finally:
        for p in recs.values():
            if p.poll() is None:
                p.kill()
                p.wait()
        em.close()
    assert codes == {"gt": 0, "plain": 0}, (tmp_path / "gt.log").read_text()
    gt_types = {ROS.ground_truth_topic: POSES_TYPE, ROS.ground_truth_markers_topic: MARKERS_TYPE,
                ROS.ground_truth_arena_topic: STRING_TYPE}

    plain = open_bag(bags["plain"])
    assert plain.complete and not set(plain.topics) & set(gt_types)  # off: not recorded, though published
    assert sorted(tag_triples(plain)) == sorted(em.published)

    meta = yaml.safe_load((bags["gt"] / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    topics = {t["topic_metadata"]["name"]: t for t in meta["topics_with_message_count"]}
    counts = {name: topics[name]["message_count"] for name in gt_types}
    # one sample per sim s (t = 0..5), the arena once
    assert counts == {ROS.ground_truth_topic: 6, ROS.ground_truth_markers_topic: 6,
                      ROS.ground_truth_arena_topic: 1}
    for name, typ in gt_types.items():
        md = topics[name]["topic_metadata"]
        assert md["type"] == typ and md["type_description_hash"] == type_hash(typ)
        assert md["offered_qos_profiles"][0]["durability"] == "transient_local"
    gt = open_bag(bags["gt"])
    assert gt.complete and sorted(tag_triples(gt)) == sorted(em.published)  # the rest as without

    mcap_file = next(bags["gt"].glob("*.mcap"))
    with open(mcap_file, "rb") as fh:
        reader = make_reader(fh, decoder_factories=[mcap_ros2_decoder.DecoderFactory()])
        summary = reader.get_summary()
        for ch in summary.channels.values():
            if ch.topic in gt_types:
                schema = summary.schemas[ch.schema_id]
                # the complete definition, dependencies included, as rosbag2 stores it
                assert schema.encoding == "ros2msg" and schema.name == gt_types[ch.topic]
                assert schema.data.decode() == message_definition(gt_types[ch.topic])
                assert ch.message_encoding == "cdr" and ch.metadata["topic_type_hash"] == type_hash(schema.name)
        decoded: dict[str, list] = {}
        for _schema, ch, _msg, obj in reader.iter_decoded_messages(topics=list(gt_types)):
            decoded.setdefault(ch.topic, []).append(obj)
    arrays = decoded[ROS.ground_truth_markers_topic]
    assert [a.markers[0].header.stamp.sec for a in arrays] == [0, 1, 2, 3, 4, 5]
    for arr in arrays:
        ns = {m.ns for m in arr.markers}
        assert {"walls", "holes", "agents"} <= ns <= {"", "walls", "holes", "agents", "encounters"}
        agents = next(m for m in arr.markers if m.ns == "agents")
        assert len(agents.points) == len(agents.colors) == 20 and agents.header.frame_id == ROS.ground_truth_frame
    assert sum(len(m.points) for a in arrays for m in a.markers if m.ns == "encounters") == em.tags_published // 2
    assert [len(p.poses) for p in decoded[ROS.ground_truth_topic]] == [20] * 6
    (tmp_path / "arena.geojson").write_text(decoded[ROS.ground_truth_arena_topic][0].data)
    assert load_arena_file(tmp_path / "arena.geojson").geometry.equals(builtin_arena("d2").geometry)

    # the stock reader and the project's typestore (what swarm-topo reads bags with) agree
    with Reader(bags["gt"]) as r:
        conns = [c for c in r.connections if c.topic == ROS.ground_truth_markers_topic]
        first = [deserialize(bytes(raw), MARKERS_TYPE) for _c, _t, raw in r.messages(connections=conns)][0]
    assert [m.ns for m in first.markers] == [m.ns for m in arrays[0].markers]
