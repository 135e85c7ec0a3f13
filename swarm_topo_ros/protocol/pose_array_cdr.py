"""A ``geometry_msgs/PoseArray`` as its CDR bytes, with numpy (pure): the message rclpy's serializer gives,
without building one ``Pose`` object per agent.

The ground truth is one PoseArray of N poses every sample (``nodes/ground_truth.py``).  Built and read as
Python messages, 250 poses cost about 1 ms a message each way: in a Table II run with ``--ground-truth``
the launcher's run monitor spent 7.5 of its 15 CPU s constructing ``Pose`` objects (cProfile, 401
messages, 100,250 poses).  Here a message is one header and one ``(N, 7)`` float64 block.

Layout (little-endian plain CDR, ``CDR_LE``; alignment counted from the end of the 4-byte encapsulation
header): ``header.stamp.sec`` int32, ``nanosec`` uint32, ``frame_id`` (uint32 length with the NUL, the
bytes, the NUL), padding to 4, the pose count uint32, and only if it is not 0 padding to 8 and per pose
``position.x, y, z, orientation.x, y, z, w`` (7 float64).  The padding bytes are zero here; rclpy's
serializer leaves whatever was in its buffer, so the bytes agree with its everywhere but there.
``test/protocol/test_pose_array_cdr.py`` checks both directions against rclpy.
"""
from __future__ import annotations

import struct

import numpy as np

from swarm_topo_ros.protocol.tag_cdr import CDR_LE_HEADER

__all__ = ["PoseArrayCdrError", "decode_pose_array", "encode_pose_array"]

_STAMP = struct.Struct("<iII")  # sec, nanosec, frame_id length (with its NUL)
_COUNT = struct.Struct("<I")
_FIELDS = 7  # position x, y, z; orientation x, y, z, w


class PoseArrayCdrError(ValueError):
    """Bytes that are not a little-endian CDR PoseArray."""


def _pad(offset: int, align: int) -> int:
    return (-offset) % align


def encode_pose_array(sec: int, nanosec: int, frame_id: str, xy: np.ndarray) -> bytes:
    """The CDR bytes of a PoseArray stamped ``(sec, nanosec)`` in ``frame_id`` whose pose i is at
    ``xy[i]`` (``(N, 2)``, the message's units, m), z = 0, identity orientation."""
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    name = frame_id.encode() + b"\x00"
    head = _STAMP.pack(sec, nanosec, len(name)) + name
    head += bytes(_pad(len(head), 4))
    head += _COUNT.pack(len(xy))
    if len(xy):
        head += bytes(_pad(len(head), 8))
    poses = np.zeros((len(xy), _FIELDS), dtype="<f8")
    poses[:, :2] = xy
    poses[:, 6] = 1.0
    return CDR_LE_HEADER + head + poses.tobytes()


def decode_pose_array(data: bytes) -> tuple[int, int, str, np.ndarray]:
    """``(sec, nanosec, frame_id, poses)`` of a PoseArray's CDR bytes; ``poses``: ``(N, 7)`` float64,
    position x, y, z and orientation x, y, z, w.  Raises :class:`PoseArrayCdrError` on bytes of another
    layout (big endian, truncated, a count that does not fit)."""
    data = bytes(data)
    if data[:4] != CDR_LE_HEADER:
        raise PoseArrayCdrError(f"not little-endian plain CDR (header {data[:4].hex()})")
    body = memoryview(data)[4:]
    if len(body) < _STAMP.size:
        raise PoseArrayCdrError(f"{len(data)} bytes: shorter than a PoseArray header")
    sec, nanosec, n_name = _STAMP.unpack_from(body, 0)
    o = _STAMP.size + n_name
    o += _pad(o, 4)
    if n_name < 1 or o + _COUNT.size > len(body):
        raise PoseArrayCdrError(f"{len(data)} bytes: frame_id of {n_name} bytes does not fit")
    frame_id = bytes(body[_STAMP.size:_STAMP.size + n_name - 1]).decode(errors="replace")
    (count,) = _COUNT.unpack_from(body, o)
    o += _COUNT.size
    if count:
        o += _pad(o, 8)
    if len(body) - o != count * _FIELDS * 8:
        raise PoseArrayCdrError(f"{len(data)} bytes: {count} poses need {count * _FIELDS * 8} after the header, "
                                f"{len(body) - o} there")
    poses = np.frombuffer(body, dtype="<f8", count=count * _FIELDS, offset=o).reshape(count, _FIELDS)
    return sec, nanosec, frame_id, poses.astype(np.float64)
