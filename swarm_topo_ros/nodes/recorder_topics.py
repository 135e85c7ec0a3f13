"""What the recorder records: its topics with their types and QoS, and an rclpy QoS as rosbag2 metadata.

:func:`recorded_topics` is the one list of the recorder's topics (the launcher's
subscriber counts are checked against it, ``test/launch/test_prepare.py``);
:func:`qos_to_rosbags` turns a publisher's offered ``QoSProfile`` into what
``metadata.yaml`` lists as ``offered_qos_profiles``, as ``ros2 bag record`` does.
"""
from __future__ import annotations

from geometry_msgs.msg import PoseArray
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String
from visualization_msgs.msg import MarkerArray

from swarm_topo_msgs.msg import Barcode, ControllerPhase, EncounterTag, SwarmStatus
from swarm_topo_ros.bag.types import (
    BARCODE_TYPE,
    CLOCK_TYPE,
    MARKERS_TYPE,
    PHASE_TYPE,
    POSES_TYPE,
    STATUS_TYPE,
    STRING_TYPE,
    TAG_TYPE,
)
from swarm_topo_ros.defaults import ROS
from swarm_topo_ros.nodes.qos import (
    barcode_qos,
    clock_qos,
    ground_truth_arena_qos,
    ground_truth_qos,
    phase_qos,
    status_qos,
    tag_qos,
)
from swarm_topo_ros.protocol.tag_shards import tag_topics

__all__ = ["recorded_topics", "qos_to_rosbags"]


def recorded_topics(tag_depth: int = ROS.tag_qos_depth, ground_truth: bool = False, tag_shards: int = 1):
    """(topic, message class, rosbag type name, subscription QoS) of every recorded topic: every tag
    topic of ``tag_shards`` shards (``protocol/tag_shards.py``), status, clock, barcodes, phases, and the
    ground-truth topics only with ``ground_truth``."""
    topics = [(t, EncounterTag, TAG_TYPE, tag_qos(tag_depth)) for t in tag_topics(tag_shards)]
    topics += [
        (ROS.status_topic, SwarmStatus, STATUS_TYPE, status_qos()),
        (ROS.clock_topic, Clock, CLOCK_TYPE, clock_qos()),
        (ROS.barcode_topic, Barcode, BARCODE_TYPE, barcode_qos()),
        (ROS.phase_topic, ControllerPhase, PHASE_TYPE, phase_qos()),
    ]
    if ground_truth:
        topics += [
            (ROS.ground_truth_topic, PoseArray, POSES_TYPE, ground_truth_qos()),
            (ROS.ground_truth_markers_topic, MarkerArray, MARKERS_TYPE, ground_truth_qos()),
            (ROS.ground_truth_arena_topic, String, STRING_TYPE, ground_truth_arena_qos()),
        ]
    return topics


def _qtime(duration):
    from rosbags.interfaces import QosTime

    ns = int(duration.nanoseconds)
    return QosTime(ns // 1_000_000_000, ns % 1_000_000_000)


def qos_to_rosbags(profile):
    """An rclpy ``QoSProfile`` as a rosbags ``Qos`` (what metadata.yaml's offered_qos_profiles lists)."""
    from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability

    def enum(cls, policy):
        return cls.__members__.get(getattr(policy, "name", str(policy)).upper(), cls.UNKNOWN)

    return Qos(enum(QosHistory, profile.history), int(profile.depth), enum(QosReliability, profile.reliability),
               enum(QosDurability, profile.durability), _qtime(profile.deadline), _qtime(profile.lifespan),
               enum(QosLiveliness, profile.liveliness), _qtime(profile.liveliness_lease_duration),
               bool(profile.avoid_ros_namespace_conventions))
