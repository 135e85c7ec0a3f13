"""Evaluation-only ground truth: the agents' positions as ``geometry_msgs/PoseArray`` (m, sim time).

The emulator publishes, when its ``ground_truth_period`` parameter is > 0,
one PoseArray every that many seconds of sim time on ``ROS.ground_truth_topic``
(``header.frame_id = ROS.ground_truth_frame``, positions in metres as ROS
expects, z = 0, identity orientation, pose i = agent i), as its CDR bytes built
with numpy (``protocol/pose_array_cdr.py``: a Python ``Pose`` per agent cost
2-4 ms a 250-pose message on each side, bench/README.md).  Viewers (RViz,
Foxglove) show it as is.  The base station never subscribes: the mapper sees
encounter tags only.  The launcher's run monitor keeps the samples and judges
each phase's barcode against the explored-region truth of its window
(:mod:`swarm_topo_ros.sim.explored`).
"""
from __future__ import annotations

import numpy as np
from geometry_msgs.msg import Pose, PoseArray
from rclpy.node import Node
from std_msgs.msg import Header

from swarm_topo_ros.defaults import ROS
from swarm_topo_ros.nodes.convert import ns_to_time, time_to_seconds
from swarm_topo_ros.nodes.qos import ground_truth_qos
from swarm_topo_ros.protocol.pose_array_cdr import decode_pose_array, encode_pose_array
from swarm_topo_ros.timebase import TIME_TOL, ns_to_stamp, seconds_to_ns, stamp_to_seconds

#: mm per m: the simulator works in mm, ROS messages in m.
MM_PER_M = 1000.0


def positions_to_pose_array(t: float, pos_mm: np.ndarray) -> PoseArray:
    """(N, 2) positions in mm at sim time ``t`` (s) -> PoseArray in m."""
    msg = PoseArray(header=Header(stamp=ns_to_time(seconds_to_ns(t)), frame_id=ROS.ground_truth_frame))
    poses = []
    for x, y in np.asarray(pos_mm, dtype=np.float64).reshape(-1, 2) / MM_PER_M:
        p = Pose()
        p.position.x, p.position.y = float(x), float(y)
        poses.append(p)
    msg.poses = poses
    return msg


def pose_array_to_positions(msg: PoseArray) -> tuple[float, np.ndarray]:
    """PoseArray -> (sim time s, (N, 2) positions in mm)."""
    xy = np.array([[p.position.x, p.position.y] for p in msg.poses], dtype=np.float64).reshape(-1, 2)
    return time_to_seconds(msg.header.stamp), xy * MM_PER_M


def positions_to_cdr(t: float, pos_mm: np.ndarray) -> bytes:
    """(N, 2) positions in mm at sim time ``t`` (s) -> the CDR bytes of :func:`positions_to_pose_array`'s
    message (the same message and length; ``test/protocol/test_pose_array_cdr.py``)."""
    sec, nanosec = ns_to_stamp(seconds_to_ns(t))
    return encode_pose_array(sec, nanosec, ROS.ground_truth_frame, np.asarray(pos_mm, dtype=np.float64) / MM_PER_M)


def cdr_to_positions(data: bytes) -> tuple[float, np.ndarray]:
    """A PoseArray's CDR bytes -> (sim time s, (N, 2) positions in mm); raises
    ``pose_array_cdr.PoseArrayCdrError`` on bytes that are not one."""
    sec, nanosec, _frame, poses = decode_pose_array(data)
    return stamp_to_seconds(sec, nanosec), poses[:, :2] * MM_PER_M


class GroundTruthPublisher:
    """Publishes the swarm's positions every ``period`` s of sim time on a node's behalf, and feeds the
    viewer stream (``viewer``: a ``ground_truth_markers.GroundTruthMarkers``, or None) in :meth:`after_step`."""

    def __init__(self, node: Node, period: float, viewer=None) -> None:
        self.period = float(period)
        self.viewer = viewer
        self._pub = node.create_publisher(PoseArray, ROS.ground_truth_topic, ground_truth_qos())
        self._next = 0.0

    def after_step(self, swarm, pairs: np.ndarray | None) -> None:
        """After a step (or at the start, ``pairs`` None): the positions if a sample is due, and the viewer's
        markers of the step's encounter onsets ``pairs`` ((k, 2) agent indices)."""
        sampled = self.maybe_publish(swarm.t, swarm.pos)
        if self.viewer is not None:
            self.viewer.update(swarm.t, swarm, pairs, sampled)

    def maybe_publish(self, t: float, pos_mm: np.ndarray) -> bool:
        """Publish if sim time ``t`` (s) reached the next sample time; returns whether it did."""
        if t + TIME_TOL < self._next:
            return False
        self._pub.publish(positions_to_cdr(t, pos_mm))
        while self._next <= t + TIME_TOL:
            self._next += self.period
        return True
