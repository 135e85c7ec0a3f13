"""Tags over two shard topics: the same map and counts as one topic, recorded per shard, replayed identically.

Issue 24's test: 2 shards with a handful of biobots give, for the same seed, the barcodes and counts of
1 shard; the recorder records every shard and replay / bag-info read them (DDS isolated per run).
"""
from __future__ import annotations

import json
import subprocess
import sys
import time

import pytest

pytest.importorskip("rclpy")
pytest.importorskip("swarm_topo_msgs.msg")

from rclpy.experimental import EventsExecutor
from rclpy.parameter import Parameter
from ros_support import (
    Emulation,
    end_recording,
    make_context,
    next_domain_id,
    ros_env,
    run_graph,
    set_process_env,
    spin_for,
    spin_until,
    start_recorder,
    stop,
)

from swarm_topo_ros.nodes.base_station import BaseStationNode
from swarm_topo_ros.nodes.convert import barcode_to_dict

RUN = {"arena": "d2", "agents": 12, "duration": 30.0, "seed": 3}
STATION = {"n_events": 500, "n_landmarks": 30}


def key(d: dict) -> tuple:
    return (tuple(d["window"]), tuple(d["betti"]), d["verdict"], tuple(map(tuple, d["barcode"]["h0"])),
            tuple(map(tuple, d["barcode"]["h1"])))


def run_in_process(tmp_path, shards: int) -> dict:
    """Emulator + base station in one process with ``shards`` tag topics; what the station took and made."""
    import rclpy

    ctx = make_context(tmp_path / f"ros_log_{shards}")
    ex = EventsExecutor(context=ctx)
    emu, bs = run_graph(ctx, ex, {**STATION, "tag_shards": shards}, **RUN, tag_shards=shards)
    try:
        topics = sorted({b.tag_publisher.topic_name for b in emu.biobots})
        per_topic = {t: sum(1 for b in emu.biobots if b.tag_publisher.topic_name == t) for t in topics}
        return {"published": emu.tags_published, "received": bs.tags_received, "admitted": bs.tags_admitted,
                "dropped": bs.tags_dropped, "events": len(bs.store.events()), "topics": per_topic,
                "barcodes": [key(barcode_to_dict(b)) for b in bs.barcodes]}
    finally:
        emu.destroy_node()
        bs.destroy_node()
        ex.shutdown()
        rclpy.try_shutdown(context=ctx)


def test_two_shards_give_the_barcodes_and_counts_of_one(tmp_path):
    one, two = run_in_process(tmp_path, 1), run_in_process(tmp_path, 2)
    assert one["topics"] == {"/encounter_tags": 12}
    assert two["topics"] == {"/encounter_tags/shard_0": 6, "/encounter_tags/shard_1": 6}  # biobot i on i mod 2
    for r in (one, two):
        assert r["received"] == r["admitted"] == r["published"] > 50 and r["dropped"] == 0
    assert (two["published"], two["events"]) == (one["published"], one["events"])
    assert len(one["barcodes"]) == 3 and two["barcodes"] == one["barcodes"]


def test_a_sharded_run_is_recorded_per_shard_and_replays_identically(tmp_path):
    from swarm_topo_ros.bag import bag_info, open_bag, read_tags

    domain = next_domain_id()
    set_process_env(tmp_path, domain)
    env = ros_env(tmp_path, domain)
    bag = tmp_path / "bag"
    rec = start_recorder(bag, env, flush_period=0.2, log=tmp_path / "recorder.log", tag_shards=2)
    em = Emulation(domain, **RUN, log_period=1000.0, min_tag_subscribers=2, tag_shards=2)
    bs = BaseStationNode(context=em.ctx, parameter_overrides=[Parameter(k, value=v) for k, v in
                                                              {**STATION, "tag_shards": 2}.items()])
    em.executor.add_node(bs)
    try:
        assert em.run(wall_timeout=90.0), "emulator did not finish"
        assert spin_until(em.executor, lambda: bs.tracker.confirmed == em.node.t, timeout=20.0)
        assert bs.wait_idle(30.0)
        spin_for(em.executor, 1.0)  # the last barcode reaches the recorder
        time.sleep(0.5)
        assert stop(rec) == 0, (tmp_path / "recorder.log").read_text()
        live = [key(barcode_to_dict(b)) for b in bs.barcodes]
    finally:
        end_recording(rec, em, bs)
    b = open_bag(bag)
    # a topic enters the bag with its first message: both shards carried tags
    assert b.complete and b.tag_topics == ["/encounter_tags/shard_0", "/encounter_tags/shard_1"]
    assert sum(b.topics[t].count for t in b.tag_topics) == em.tags_published
    t, i, j = read_tags(b)  # both shards, merged
    assert sorted(zip(t.tolist(), i.tolist(), j.tolist())) == sorted(em.published)
    info = bag_info(b)
    assert info["complete"] and info["tags_missing"] == 0 and info["tags"]["count"] == em.tags_published
    assert info["tags"]["topics"] == b.tag_topics
    out = tmp_path / "replay"
    r = subprocess.run([sys.executable, "-m", "swarm_topo_ros.cli", "replay", str(bag), "--fast",
                        "--domain-id", str(next_domain_id()), "--n-events", "500", "--n-landmarks", "30",
                        "--out", str(out)], env=env, capture_output=True, text=True, timeout=180)
    assert r.returncode == 0, r.stdout + r.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["comparison"]["match"] and s["comparison"]["identical"] == len(live) >= 3
    assert s["base_station"]["tags_admitted"] == em.tags_published
