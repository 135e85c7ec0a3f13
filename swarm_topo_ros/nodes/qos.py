"""QoS profiles of the node graph, exactly as in ``docs/ros_graph.md`` (the contract)."""
from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from swarm_topo_ros.defaults import ROS


def tag_qos(depth: int = ROS.tag_qos_depth) -> QoSProfile:
    """``/encounter_tags``: reliable, keep_last ``depth``, volatile."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=int(depth),
                      reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)


def status_qos() -> QoSProfile:
    """``/swarm/status``: reliable, depth 100, volatile."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                      reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)


def clock_qos() -> QoSProfile:
    """``/clock`` publisher: reliable, depth 10 (rclpy's time source subscribes best effort, compatible)."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                      reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)


def barcode_qos() -> QoSProfile:
    """``/barcodes``: reliable, transient local, depth 50 (a late subscriber gets the last 50)."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=50,
                      reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def phase_qos() -> QoSProfile:
    """``/controller/phase``: reliable, transient local, depth 1."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                      reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


#: Topic of the emulator's lossless-accounting heartbeat.
STATUS_TOPIC = "/swarm/status"
#: Topic of the simulated clock.
CLOCK_TOPIC = "/clock"
