"""The emulator's opt-in viewer stream (publish_ground_truth): markers, the latched arena, no effect on barcodes."""
from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("rclpy")
pytest.importorskip("swarm_topo_msgs.msg")

from geometry_msgs.msg import PoseArray
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.parameter import Parameter
from ros_support import spin_until
from std_msgs.msg import String
from test_graph import run_graph
from visualization_msgs.msg import Marker, MarkerArray

from swarm_topo_ros.defaults import ROS, VIEWER
from swarm_topo_ros.nodes.convert import barcode_to_dict, time_to_seconds
from swarm_topo_ros.nodes.emulator import EmulatorNode
from swarm_topo_ros.nodes.ground_truth import pose_array_to_positions
from swarm_topo_ros.nodes.ground_truth_markers import scene_markers
from swarm_topo_ros.nodes.qos import ground_truth_arena_qos, ground_truth_qos
from swarm_topo_ros.sim.arena import builtin_arena, load_arena_file
from swarm_topo_ros.sim.scene import STATE_STOPPED, STATE_WALK, STATE_WALL, arena_rings

#: two barcodes in 10 s of sim time (a short run: a few wall s each)
BASE = {"barcode_period": 5.0}
COLORS = {STATE_WALK: VIEWER.walk_color, STATE_WALL: VIEWER.wall_follow_color, STATE_STOPPED: VIEWER.stopped_color}


def _rgba(c) -> tuple:
    return tuple(np.float32([c.r, c.g, c.b, c.a]).tolist())


def _by_ns(arr: MarkerArray) -> dict[str, list[Marker]]:
    out: dict[str, list[Marker]] = {}
    for m in arr.markers:
        out.setdefault(m.ns, []).append(m)
    return out


def test_scene_markers_namespaces_units_colours_and_lifetime():
    walls, holes = arena_rings(builtin_arena("d2"))
    pos = np.array([[100.0, 0.0], [0.0, -250.0], [12.5, 40.0]])  # mm
    states = np.array([STATE_WALK, STATE_WALL, STATE_STOPPED], dtype=np.int8)
    arr = scene_markers(7.5, walls, holes, pos, states, np.array([[1000.0, 2000.0]]), 7, first=True)
    assert arr.markers[0].action == Marker.DELETEALL
    ns = _by_ns(arr)
    assert {k: len(v) for k, v in ns.items()} == {"": 1, "walls": 1, "holes": 1, "agents": 1, "encounters": 1}
    for m in arr.markers:
        assert m.header.frame_id == ROS.ground_truth_frame and time_to_seconds(m.header.stamp) == 7.5
    wall, hole, agents, enc = ns["walls"][0], ns["holes"][0], ns["agents"][0], ns["encounters"][0]
    assert wall.type == hole.type == Marker.LINE_STRIP and len(wall.points) == len(walls[0])
    assert wall.points[0].x == walls[0][0, 0] / 1000.0 and wall.scale.x == VIEWER.wall_width / 1000.0  # m
    assert agents.type == Marker.POINTS and [(p.x, p.y) for p in agents.points] == [
        (0.1, 0.0), (0.0, -0.25), (0.0125, 0.04)]
    assert [_rgba(c) for c in agents.colors] == [tuple(np.float32(COLORS[s]).tolist()) for s in states]
    assert enc.type == Marker.SPHERE_LIST and enc.id == 7 and (enc.points[0].x, enc.points[0].y) == (1.0, 2.0)
    assert enc.lifetime.sec + enc.lifetime.nanosec * 1e-9 == VIEWER.encounter_lifetime
    assert wall.lifetime.sec == wall.lifetime.nanosec == 0  # walls, holes and agents stay until replaced
    # not the first sample and no encounter since the previous one: no DELETEALL, no encounter marker
    later = _by_ns(scene_markers(8.5, walls, holes, pos, states, np.zeros((0, 2)), 8))
    assert sorted(later) == ["agents", "holes", "walls"]


def test_markers_follow_the_swarm_the_arena_is_latched_and_no_barcode_changes(ros_context, executor, tmp_path):
    arrays: list[MarkerArray] = []
    poses: dict[float, np.ndarray] = {}
    probe = Node("viewer_probe", context=ros_context)
    probe.create_subscription(MarkerArray, ROS.ground_truth_markers_topic, arrays.append, ground_truth_qos())
    probe.create_subscription(PoseArray, ROS.ground_truth_topic,
                              lambda m: poses.__setitem__(*pose_array_to_positions(m)), ground_truth_qos())
    executor.add_node(probe)
    # ground_truth_period left at 0: publish_ground_truth samples (markers and poses) every EXPLORED.sample_period = 1 s
    emu, bs = run_graph(ros_context, executor, BASE, arena="d2", agents=30, duration=10.0, seed=4,
                        publish_ground_truth=True)
    assert spin_until(executor, lambda: len(arrays) >= 11, timeout=10.0)
    with_gt = [barcode_to_dict(b) for b in bs.barcodes]
    events = bs.store.events()
    n_tags = emu.tags_published
    # the arena: published once at start-up, a reader that joins after the run still gets it (latched)
    texts: list[str] = []
    probe.create_subscription(String, ROS.ground_truth_arena_topic, lambda m: texts.append(m.data),
                              ground_truth_arena_qos())
    assert spin_until(executor, lambda: texts, timeout=10.0)
    # in the graph as `ros2 topic list -t` shows it, published by the emulator
    graph = dict(probe.get_topic_names_and_types())
    assert graph[ROS.ground_truth_markers_topic] == ["visualization_msgs/msg/MarkerArray"]
    assert graph[ROS.ground_truth_arena_topic] == ["std_msgs/msg/String"]
    assert probe.count_publishers(ROS.ground_truth_markers_topic) == probe.count_publishers(
        ROS.ground_truth_arena_topic) == 1
    emu.destroy_node()
    bs.destroy_node()

    stamps = [time_to_seconds(a.markers[0].header.stamp) for a in arrays]
    assert stamps == [float(k) for k in range(11)] and sorted(poses) == stamps  # one array per sample, in order
    assert arrays[0].markers[0].action == Marker.DELETEALL
    assert all(m.action == Marker.ADD for a in arrays[1:] for m in a.markers)
    palette = {tuple(np.float32(c).tolist()) for c in COLORS.values()}
    n_enc = []
    for t, arr in zip(stamps, arrays):
        ns = _by_ns(arr)
        assert len(ns["walls"]) == 1 and len(ns["holes"]) == 1 and len(ns["agents"]) == 1  # d2: one hole
        agents = ns["agents"][0]
        xy = np.array([[p.x, p.y] for p in agents.points]) * 1000.0
        np.testing.assert_allclose(xy, poses[t], atol=1e-9)  # the same positions as /ground_truth/poses
        assert len(agents.colors) == 30 and {_rgba(c) for c in agents.colors} <= palette
        enc = ns.get("encounters", [])
        assert len(enc) <= 1 and all(m.id == stamps.index(t) for m in enc)
        n_enc.append(len(enc[0].points) if enc else 0)
    # every encounter appears once, at the first sample after it: the base station's events per sample interval
    assert sum(n_enc) == n_tags // 2 == len(events) > 0
    assert n_enc == [0] + [int(np.sum((events.t > t - 1 + 1e-9) & (events.t <= t + 1e-9))) for t in stamps[1:]]
    assert len({_rgba(c) for a in arrays for c in _by_ns(a)["agents"][0].colors}) >= 2  # states do change
    (tmp_path / "arena.geojson").write_text(texts[-1])  # the format --arena FILE reads, mm
    assert load_arena_file(tmp_path / "arena.geojson").geometry.equals(builtin_arena("d2").geometry)

    # and a run without any ground truth gives the very same barcodes and events
    emu2, bs2 = run_graph(ros_context, executor, BASE, arena="d2", agents=30, duration=10.0, seed=4)
    without = [barcode_to_dict(b) for b in bs2.barcodes]
    events2 = bs2.store.events()
    # off: the emulator publishes none of the ground-truth topics
    gt_topics = (ROS.ground_truth_topic, ROS.ground_truth_markers_topic, ROS.ground_truth_arena_topic)
    assert spin_until(executor, lambda: not any(probe.count_publishers(t) for t in gt_topics), timeout=5.0)
    assert emu2.tags_published == n_tags
    emu2.destroy_node()
    bs2.destroy_node()
    np.testing.assert_array_equal(events.t, events2.t)
    np.testing.assert_array_equal(events.a, events2.a)
    np.testing.assert_array_equal(events.b, events2.b)
    # everything but the running tag counters (how many had arrived when it was published)
    strip = lambda ds: [{k: v for k, v in d.items() if not k.startswith(("tags_", "rejected"))} for d in ds]  # noqa: E731
    diff = [(k, a[k], b[k]) for a, b in zip(strip(with_gt), strip(without)) for k in a if a[k] != b[k]]
    assert not diff and len(with_gt) == len(without) == 2, diff[:3]


def test_bad_ground_truth_parameters_are_refused_with_their_names(ros_context):
    def make(**params):
        return EmulatorNode(context=ros_context, parameter_overrides=[
            Parameter("agents", value=2), *(Parameter(k, value=v) for k, v in params.items())])

    for period in (-1.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="ground_truth_period"):
            make(publish_ground_truth=True, ground_truth_period=period)
    with pytest.raises(ParameterException, match="publish_ground_truth"):  # node_main: one [ERROR] line, exit 2
        make(publish_ground_truth="yes")
