"""The emulator's evaluation-only ground truth: PoseArray positions, and no effect on the barcodes."""
from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("rclpy")
pytest.importorskip("swarm_topo_msgs.msg")

from geometry_msgs.msg import PoseArray
from rclpy.node import Node
from test_graph import run_graph

from swarm_topo_ros.defaults import ROS
from swarm_topo_ros.nodes.convert import barcode_to_dict
from swarm_topo_ros.nodes.ground_truth import pose_array_to_positions, positions_to_pose_array
from swarm_topo_ros.nodes.qos import ground_truth_qos
from swarm_topo_ros.sim.arena import load_arena
from swarm_topo_ros.sim.run import simulate


def test_pose_array_round_trip_in_metres():
    pos = np.array([[12.5, -3.0], [1000.0, 250.25]])
    msg = positions_to_pose_array(7.3, pos)
    assert msg.header.frame_id == ROS.ground_truth_frame
    assert msg.poses[1].position.x == 1.0 and msg.poses[1].position.y == 0.25025  # m
    t, back = pose_array_to_positions(msg)
    assert t == 7.3 and np.allclose(back, pos)


def test_ground_truth_is_the_simulators_positions_and_changes_no_barcode(ros_context, executor):
    seen: dict[float, np.ndarray] = {}
    probe = Node("gt_probe", context=ros_context)
    probe.create_subscription(PoseArray, ROS.ground_truth_topic,
                              lambda m: seen.__setitem__(*pose_array_to_positions(m)), ground_truth_qos())
    executor.add_node(probe)
    emu, bs = run_graph(ros_context, executor, arena="d1", agents=30, duration=20.0, seed=4,
                        ground_truth_period=1.0)
    with_gt = [barcode_to_dict(b) for b in bs.barcodes]
    emu.destroy_node()
    bs.destroy_node()
    # one sample per sim second, t = 0..20, equal to an offline simulation's frames (same seed)
    assert sorted(seen) == [float(k) for k in range(21)]
    ref = simulate(load_arena("d1"), 30, 20.0, "NM", seed=4, record_every=1.0)
    for t, frame in zip(ref.times, ref.frames):
        assert np.allclose(seen[round(float(t), 6)], frame, atol=1e-6)
    # and without it the base station publishes the very same barcodes
    emu2, bs2 = run_graph(ros_context, executor, arena="d1", agents=30, duration=20.0, seed=4)
    without = [barcode_to_dict(b) for b in bs2.barcodes]
    # everything but the running tag counters (how many had arrived when it was published)
    strip = lambda ds: [{k: v for k, v in d.items() if not k.startswith(("tags_", "rejected"))} for d in ds]  # noqa: E731
    diff = [(k, a[k], b[k]) for a, b in zip(strip(with_gt), strip(without)) for k in a if a[k] != b[k]]
    assert not diff and len(with_gt) == len(without) == 2, diff[:3]
    emu2.destroy_node()
    bs2.destroy_node()
