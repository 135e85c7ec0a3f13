"""QoS profiles of the node graph, exactly as in ``docs/ros_graph.md`` (the contract)."""
from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from swarm_topo_ros.defaults import ROS


def tag_qos(depth: int = ROS.tag_qos_depth) -> QoSProfile:
    """``/encounter_tags``: reliable, keep_last ``depth``, volatile."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=int(depth),
                      reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)


def tag_subscription_qos() -> QoSProfile:
    """``/encounter_tags`` on the base station side: reliable, KEEP_ALL, volatile.

    Measured (bench/README.md, "ROS graph"): with KEEP_LAST a reader that falls
    more than its depth behind 250 writers in another process silently
    replaces unread tags (41 tags lost in 200 s of d3 sim), and the lossless
    protocol then waits for ever.  KEEP_ALL makes a full reader refuse new
    samples instead, and the reliable writers (KEEP_LAST ``ROS.tag_qos_depth``
    each, far more than one biobot publishes in a window) re-send them.
    History is not part of QoS matching: this reader matches the contract's writers.
    """
    return QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)


def status_qos() -> QoSProfile:
    """``/swarm/status``: reliable, depth 100, transient local.

    Transient local so that a subscriber that matched late (discovery of a
    250-node process takes seconds) still gets the newest statuses, among
    them the final one of a short run.
    """
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=ROS.status_qos_depth,
                      reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def clock_qos() -> QoSProfile:
    """``/clock`` publisher: reliable, depth 10 (rclpy's time source subscribes best effort, compatible)."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=ROS.clock_qos_depth,
                      reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)


def barcode_qos() -> QoSProfile:
    """``/barcodes``: reliable, transient local, depth 50 (a late subscriber gets the last 50)."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=ROS.barcode_qos_depth,
                      reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def phase_qos() -> QoSProfile:
    """``/controller/phase``: reliable, transient local, depth ``ROS.phase_qos_depth`` (100: every phase
    message of a run, so neither a slow reader nor a late one misses a phase)."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=ROS.phase_qos_depth,
                      reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def ground_truth_qos() -> QoSProfile:
    """``/ground_truth/poses`` and ``/ground_truth/markers``: reliable, transient local, depth
    ``ROS.ground_truth_depth`` (at 1 sample per sim s, a reader that joins late still gets the whole
    of a 20 min run; a volatile viewer, RViz's default, matches too and gets what follows)."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=ROS.ground_truth_depth,
                      reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def ground_truth_arena_qos() -> QoSProfile:
    """``/ground_truth/arena``: reliable, transient local, depth 1 (latched: published once, every
    reader that joins later gets it)."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                      reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def recorder_status_qos() -> QoSProfile:
    """``/recorder/status``: reliable, transient local, depth 1 (a reader that joins late gets the newest),
    the profile of ``/ground_truth/arena``."""
    return ground_truth_arena_qos()


def recorder_subscription_qos(offered: QoSProfile) -> QoSProfile:
    """What the recorder subscribes with to a topic whose writers offer ``offered``: the same reliability and
    durability, KEEP_ALL history (history is not part of QoS matching).

    A KEEP_LAST reader that falls more than its depth behind replaces unread messages: measured, a
    recorder stalled for 8 s in a Table II run kept 3,651 statuses with the contract's depth 100, where
    one that is not stalled keeps about 4,000.
    """
    return QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=offered.reliability,
                      durability=offered.durability)
