"""A PoseArray's CDR bytes with numpy: byte for byte what rclpy's serializer gives, and back."""
from __future__ import annotations

import struct

import numpy as np
import pytest

from swarm_topo_ros.protocol.pose_array_cdr import PoseArrayCdrError, decode_pose_array, encode_pose_array


def _message(sec, nanosec, frame_id, xy):
    from builtin_interfaces.msg import Time
    from geometry_msgs.msg import Pose, PoseArray
    from std_msgs.msg import Header

    poses = []
    for x, y in xy:
        p = Pose()
        p.position.x, p.position.y = float(x), float(y)
        poses.append(p)
    return PoseArray(header=Header(stamp=Time(sec=sec, nanosec=nanosec), frame_id=frame_id), poses=poses)


# frame ids of 0-4 characters: every padding before the count and before the poses
@pytest.mark.parametrize("frame_id", ["", "a", "ab", "abc", "arena", "map_frame"])
@pytest.mark.parametrize("n", [0, 1, 3, 250])
def test_the_bytes_are_rclpys_and_decode_back(frame_id, n):
    pytest.importorskip("geometry_msgs.msg")
    from geometry_msgs.msg import PoseArray
    from rclpy.serialization import deserialize_message, serialize_message

    xy = np.random.default_rng(n).uniform(-2.0, 2.0, (n, 2))
    data = encode_pose_array(12, 300_000_000, frame_id, xy)
    theirs = serialize_message(_message(12, 300_000_000, frame_id, xy))
    # the same length and the same bytes but the padding (zero here, rclpy leaves its buffer's bytes)
    assert len(data) == len(theirs)
    assert sum(a != b for a, b in zip(data, theirs)) <= 7
    assert decode_pose_array(theirs)[:3] == decode_pose_array(data)[:3]
    np.testing.assert_array_equal(decode_pose_array(theirs)[3], decode_pose_array(data)[3])
    sec, nanosec, frame, poses = decode_pose_array(data)
    assert (sec, nanosec, frame) == (12, 300_000_000, frame_id) and poses.shape == (n, 7)
    np.testing.assert_array_equal(poses[:, :2], xy)
    assert np.all(poses[:, 2:6] == 0.0) and np.all(poses[:, 6] == 1.0)
    back = deserialize_message(data, PoseArray)
    assert [(p.position.x, p.position.y) for p in back.poses] == [tuple(r) for r in xy.tolist()]


def test_the_launchers_positions_round_trip_in_mm_and_match_the_message_builder():
    pytest.importorskip("geometry_msgs.msg")
    from rclpy.serialization import serialize_message

    from swarm_topo_ros.nodes.ground_truth import cdr_to_positions, positions_to_cdr, positions_to_pose_array

    pos = np.array([[100.0, 250.5], [1999.9, 0.0]])
    data = positions_to_cdr(7.3, pos)
    theirs = serialize_message(positions_to_pose_array(7.3, pos))
    assert len(data) == len(theirs)
    for d in (data, theirs):
        t, back = cdr_to_positions(d)
        assert t == 7.3 and np.allclose(back, pos, rtol=0, atol=1e-9)


def test_bytes_of_another_layout_are_refused_with_the_reason():
    good = encode_pose_array(1, 2, "arena", np.zeros((3, 2)))
    with pytest.raises(PoseArrayCdrError, match="not little-endian"):
        decode_pose_array(b"\x00\x00\x00\x00" + good[4:])
    with pytest.raises(PoseArrayCdrError, match="3 poses need 168"):
        decode_pose_array(good[:-8])
    with pytest.raises(PoseArrayCdrError, match="shorter than a PoseArray header"):
        decode_pose_array(good[:10])
    with pytest.raises(PoseArrayCdrError, match="does not fit"):
        decode_pose_array(good[:4] + struct.pack("<iII", 1, 2, 10_000))
