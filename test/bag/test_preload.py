"""Preloading a base station from a bag (bag/preload.py): the station ends in the state of one fed the same
messages live (counts, confirmed time, barcodes), and the live tags that are also in the bag count once.

No DDS traffic: the nodes are created on ``ros_context`` (root conftest) and fed directly.
"""
from __future__ import annotations

import time

import pytest

pytest.importorskip("swarm_topo_msgs.msg")
from builtin_interfaces.msg import Time
from rclpy.parameter import Parameter
from rclpy.serialization import serialize_message
from std_msgs.msg import Header

from swarm_topo_msgs.msg import ControllerPhase, EncounterTag, SwarmStatus
from swarm_topo_ros.bag import BagWriter
from swarm_topo_ros.bag.compare import compare_barcodes
from swarm_topo_ros.bag.preload import preload_base_station
from swarm_topo_ros.bag.types import PHASE_TYPE, STATUS_TYPE, TAG_TYPE
from swarm_topo_ros.defaults import ROS
from swarm_topo_ros.nodes.base_station import BaseStationNode
from swarm_topo_ros.nodes.convert import barcode_to_dict
from swarm_topo_ros.sim.arena import load_arena
from swarm_topo_ros.sim.run import simulate
from swarm_topo_ros.timebase import NS_PER_S, ns_to_stamp, seconds_to_ns, stamp_to_ns

N_AGENTS, DURATION = 40, 30  # biobots; s of sim time, one status per s
STATION = [Parameter("window", Parameter.Type.DOUBLE, 10.0), Parameter("n_events", Parameter.Type.INTEGER, 300),
           Parameter("n_landmarks", Parameter.Type.INTEGER, 20),
           Parameter("barcode_period", Parameter.Type.DOUBLE, 10.0),
           Parameter("compute_in_thread", Parameter.Type.BOOL, False)]
#: Log times: everything recorded a minute before the station starts, but the tags of the last LATE_S s of
#: sim time 1 s before.
OLD_S, RECENT_S, LATE_S = 60.0, 1.0, 5


def _stamp(t_ns: int) -> Time:
    sec, nanosec = ns_to_stamp(t_ns)
    return Time(sec=sec, nanosec=nanosec)


def _run_messages() -> list[tuple[str, str, object]]:
    """A 30 s emulated run as the recorder receives it: per sim second its tags (both of each encounter),
    then the status; phase I (WF, 0..15 s) at the start, phase II (WF, from 15 s) at 15 s."""
    ev = simulate(load_arena("d2"), N_AGENTS, float(DURATION), "WF", seed=3).events
    tags = sorted((seconds_to_ns(t), x, y) for t, a, b in zip(ev.t.tolist(), ev.a.tolist(), ev.b.tolist(),
                                                              strict=True)
                  for x, y in ((a, b), (b, a)))
    phase = {0: ControllerPhase(header=Header(stamp=_stamp(0)), index=0, name="I", motion="WF",
                                tau_exit=float("inf"), t_start=0.0, t_end=15.0),
             15: ControllerPhase(header=Header(stamp=_stamp(15 * NS_PER_S)), index=1, name="II", motion="WF",
                                 tau_exit=float("inf"), t_start=15.0, t_end=float("inf"))}
    out, k = [], 0
    for s in range(DURATION + 1):
        if s in phase:
            out.append((ROS.phase_topic, PHASE_TYPE, phase[s]))
        while k < len(tags) and tags[k][0] <= s * NS_PER_S:
            out.append((ROS.tag_topic, TAG_TYPE, EncounterTag(stamp=_stamp(tags[k][0]), observer=tags[k][1],
                                                              observed=tags[k][2])))
            k += 1
        out.append((ROS.status_topic, STATUS_TYPE, SwarmStatus(stamp=_stamp(s * NS_PER_S), tags_published=k,
                                                               n_agents=N_AGENTS, hold_until=float("inf"))))
    assert k == len(tags) > 200
    return out


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    """(bag path, messages, the station's start = now ns, the tags logged within the last RECENT_S s)."""
    msgs = _run_messages()
    now = time.time_ns()
    bag = tmp_path_factory.mktemp("preload") / "bag"
    late_from = (DURATION - LATE_S) * NS_PER_S
    recent = []
    with BagWriter(bag) as w:
        for n, (topic, typ, msg) in enumerate(msgs):
            if not w.has_topic(topic):
                w.add_topic(topic, typ)
            late = topic == ROS.tag_topic and stamp_to_ns(msg.stamp.sec, msg.stamp.nanosec) > late_from
            log_ns = now - seconds_to_ns(RECENT_S if late else OLD_S) + 1000 * n
            w.write(topic, log_ns, serialize_message(msg))
            if late:
                recent.append(msg)
    return bag, msgs, now, recent


def _fed_live(ctx, msgs) -> BaseStationNode:
    node = BaseStationNode(context=ctx, parameter_overrides=STATION)
    ingest = {ROS.tag_topic: node.ingest_tag, ROS.status_topic: node.ingest_status, ROS.phase_topic: node.ingest_phase}
    for topic, _typ, msg in msgs:
        ingest[topic](msg)
    return node


def test_preloaded_station_is_the_station_fed_live(ros_context, recorded):
    bag, msgs, now, _recent = recorded
    n_tags = sum(t == ROS.tag_topic for t, _, _ in msgs)
    live = _fed_live(ros_context, msgs)
    pre = BaseStationNode(context=ros_context, parameter_overrides=STATION)
    try:
        preload_base_station(pre, bag, settle_s=0.0, subscribed_ns=now)
        for node in (live, pre):
            assert node.tags_received == node.tags_admitted == n_tags and node.tags_dropped == 0
            assert node.tracker.confirmed == float(DURATION) and node.tracker.missing == 0
            assert node.n_agents == N_AGENTS
        a = [barcode_to_dict(m) for m in live.barcodes]
        b = [barcode_to_dict(m) for m in pre.barcodes]
        # periodic at 10, 20, 30 s, and phase I's end at 15 s
        assert sorted((d["window"][1], d["phase_end"]) for d in b) == [(10.0, False), (15.0, True), (20.0, False),
                                                                      (30.0, False)]
        cmp = compare_barcodes(a, b)
        assert cmp["match"] and cmp["identical"] == 4
        assert [(d["tags_received"], d["tags_admitted"]) for d in a] == [(d["tags_received"], d["tags_admitted"])
                                                                         for d in b]
    finally:
        live.destroy_node()
        pre.destroy_node()


def test_live_tags_also_in_the_bag_count_once(ros_context, recorded):
    bag, msgs, now, recent = recorded
    pre = BaseStationNode(context=ros_context, parameter_overrides=STATION)
    try:
        is_dup = preload_base_station(pre, bag, settle_s=0.0, overlap_s=5.0, subscribed_ns=now)
        old = next(m for t, _, m in msgs if t == ROS.tag_topic)
        assert len(recent) >= 10  # (deterministic: 10 with seed 3)
        assert [is_dup(m) for m in recent] == [True] * len(recent)  # logged 1 s before: may arrive live too
        assert [is_dup(m) for m in recent] == [False] * len(recent)  # each is taken once
        assert not is_dup(old)  # logged a minute before the station subscribed: not live any more
        assert not is_dup(EncounterTag(stamp=_stamp(31 * NS_PER_S), observer=1, observed=2))  # not in the bag
    finally:
        pre.destroy_node()


def test_the_seed_bag_parameter_preloads(ros_context, recorded):
    bag, msgs, _now, _recent = recorded
    tic = time.monotonic()
    node = BaseStationNode(context=ros_context,
                           parameter_overrides=STATION + [Parameter("seed_bag", Parameter.Type.STRING, str(bag))])
    try:
        assert time.monotonic() - tic >= 0.9  # the bag is read settle_s (1 s) after subscribing
        assert node.tags_received == sum(t == ROS.tag_topic for t, _, _ in msgs)
        assert node.tracker.confirmed == float(DURATION) and len(node.barcodes) == 4
    finally:
        node.destroy_node()


def test_a_seed_bag_that_is_not_a_bag_is_one_line(ros_context, tmp_path):
    with pytest.raises(ValueError, match=r"^parameter seed_bag: .*nope: no such bag directory$"):
        BaseStationNode(context=ros_context, parameter_overrides=STATION + [
            Parameter("seed_bag", Parameter.Type.STRING, str(tmp_path / "nope"))])
