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
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bag"))
from harness import Emulation, ros_env, set_process_env, start_recorder, stop, unique_domain  # noqa: E402

from swarm_topo_ros.bag import open_bag, read_statuses, read_tags  # noqa: E402
from swarm_topo_ros.bag.types import TAG_TYPE, type_hash  # noqa: E402


def record_run(tmp_path: Path, sig, *, settle: float = 1.0, **emu):
    domain = unique_domain()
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
        if rec.poll() is None:
            rec.kill()
            rec.wait()
        em.close()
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
    with pytest.raises(Exception):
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
    domain = unique_domain()
    env = ros_env(tmp_path, domain)
    (tmp_path / "bag").mkdir()
    out = subprocess.run([sys.executable, "-m", "swarm_topo_ros.nodes.recorder", str(tmp_path / "bag")], env=env,
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 2 and "exists already" in out.stderr + out.stdout
