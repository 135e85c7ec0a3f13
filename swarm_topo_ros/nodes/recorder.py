"""The recorder node: the node graph's topics into a rosbag2 bag (metadata.yaml + MCAP, Jazzy format).

``RecorderNode`` ("recorder") subscribes *serialized* (``raw=True``: the CDR bytes go to the bag
untouched) to the topics of :func:`~swarm_topo_ros.nodes.recorder_topics.recorded_topics` (tags, status,
clock, barcodes, phases; with ``ground_truth`` the three evaluation-only ``/ground_truth/*`` topics),
every reader KEEP_ALL (``qos.recorder_subscription_qos``: a reader that falls behind never replaces an
unread message), and appends each message to the bag as it is taken (:class:`swarm_topo_ros.bag.BagWriter`).
A topic enters the bag with its first message, with the QoS profiles its publishers offer (as
``ros2 bag record`` does).

Nothing is lost by construction (``docs/ros_graph.md``, "Recording"): the recorder keeps the lossless
account of what it wrote (:class:`~swarm_topo_ros.bag.coverage.RecordingProgress`) and publishes
``/recorder/status`` every ``ROS.recorder_status_period`` wall s while it changes, and once more,
``closed`` true, when the bag is closed; the emulator's ``recorder_hold`` keeps the swarm within
``max_lead`` s and ``ROS.recorder_max_backlog`` tags of it.

Log time = *receive time*, wall clock (ns since the epoch), what ``ros2 bag record`` writes without
``--use-sim-time``; the sim time is inside the messages.  Every ``flush_period`` wall s the pending MCAP
chunk is written.  SIGINT/SIGTERM: drain what DDS has delivered (until ``drain_s`` wall s pass without a
message), close the MCAP, write ``metadata.yaml``, exit 0.  SIGKILL leaves an MCAP without summary that
``swarm-topo bag-repair BAG`` makes complete again.

Parameters (read-only):
    bag (str): the bag directory to create (required; must not exist).
    flush_period (double, wall s): write the pending chunk this often (default 0.5).
    drain_s (double, wall s): on shutdown, quiet time that ends the drain (default 0.3).
    tag_qos_depth (int): the writers' keep_last depth written into the bag's offered QoS (default
        ROS.tag_qos_depth); the recorder's own tag reader is KEEP_ALL.
    ground_truth (bool): also record the three ground-truth topics (default false).
    tag_shards (int): the run's tag topics (``protocol/tag_shards.py``; default 1): every shard is
        recorded, each as its own topic of the bag.
"""
from __future__ import annotations

import time

from rclpy.clock import Clock as RclClock
from rclpy.clock import ClockType
from rclpy.context import Context
from rclpy.node import Node
from rclpy.parameter import Parameter

from swarm_topo_msgs.msg import RecorderStatus
from swarm_topo_ros.bag.coverage import RecordingProgress
from swarm_topo_ros.bag.writer import BagWriter
from swarm_topo_ros.defaults import ROS
from swarm_topo_ros.nodes.convert import ns_to_time
from swarm_topo_ros.nodes.params import read_only
from swarm_topo_ros.nodes.qos import (
    recorder_status_qos,
    recorder_subscription_qos,
)
from swarm_topo_ros.nodes.recorder_topics import qos_to_rosbags, recorded_topics
from swarm_topo_ros.protocol.tag_shards import is_tag_topic, validate_shards

__all__ = ["RecorderNode", "main"]


class RecorderNode(Node):
    """Topics -> bag (see the module docstring).

    Args:
        context: rclpy context (default: the global one).
        parameter_overrides: list of ``rclpy.parameter.Parameter`` (``bag`` at least).

    Attributes:
        writer: the open :class:`~swarm_topo_ros.bag.BagWriter`.
        received: messages written, per topic.
        last_receive: ``time.monotonic()`` of the latest message.
        progress: the lossless account of the tags and statuses written
            (:class:`~swarm_topo_ros.bag.coverage.RecordingProgress`).
    """

    def __init__(self, *, context: Context | None = None, parameter_overrides: list[Parameter] | None = None) -> None:
        super().__init__("recorder", context=context, parameter_overrides=parameter_overrides)
        p = self.declare_parameter
        bag = str(p("bag", "", read_only("bag directory to create (must not exist)")).value)
        self.flush_period = float(p("flush_period", 0.5, read_only("wall s between chunk flushes")).value)
        self.drain_s = float(p("drain_s", 0.3, read_only("on shutdown, quiet wall s that end the drain")).value)
        depth = int(p("tag_qos_depth", ROS.tag_qos_depth, read_only("keep_last depth of the tag writers, as recorded in the bag's offered QoS")).value)
        ground_truth = p("ground_truth", False, read_only("also record the /ground_truth/* topics")).value
        shards = validate_shards(p("tag_shards", 1, read_only("tag topics of the run (1 = /encounter_tags)")).value)
        if not bag:
            raise ValueError("recorder: parameter 'bag' (the bag directory to create) is required")
        if not (self.flush_period > 0 and self.drain_s >= 0 and depth >= 1 and isinstance(ground_truth, bool)):
            raise ValueError(f"bad recorder parameters: flush_period={self.flush_period} (> 0), "
                             f"drain_s={self.drain_s} (>= 0), tag_qos_depth={depth} (>= 1), "
                             f"ground_truth={ground_truth!r} (true or false)")
        self.writer = BagWriter(bag, custom_data={
            "swarm_topo.recorder": "swarm_topo_ros recorder node",
            "swarm_topo.log_time": "receive time, system clock, ns since the epoch",
        }).open()
        self.received: dict[str, int] = {}
        self.last_receive = time.monotonic()
        self._types: dict[str, tuple[str, object]] = {}
        self._closed = False
        self.progress = RecordingProgress()
        self._published_progress: tuple | None = None
        self._progress_pub = self.create_publisher(RecorderStatus, ROS.recorder_status_topic, recorder_status_qos())
        for topic, cls, typ, qos in recorded_topics(depth, ground_truth, shards):
            self._types[topic] = (typ, qos)
            self.received[topic] = 0
            # KEEP_ALL readers; the bag's metadata keeps the writers' profiles
            self.create_subscription(cls, topic, self._callback(topic), recorder_subscription_qos(qos), raw=True)
        steady = RclClock(clock_type=ClockType.STEADY_TIME)
        self._flush_timer = self.create_timer(self.flush_period, self.flush, clock=steady)
        self._progress_timer = self.create_timer(ROS.recorder_status_period, self.publish_progress, clock=steady)
        self.publish_progress()
        self.get_logger().info(f"recording {', '.join(self._types)} into {self.writer.path} "
                               f"(flush every {self.flush_period} s)")

    @property
    def bag_path(self):
        return self.writer.path

    def _callback(self, topic: str):
        write = self.writer.write
        account = self.progress.add_tag if is_tag_topic(topic) else {ROS.status_topic: self.progress.add_status}.get(topic)

        def on_message(data: bytes) -> None:
            if self._closed:
                return
            now = time.time_ns()
            if not self.writer.has_topic(topic):
                self._add_topic(topic)
            write(topic, now, data)
            if account is not None:  # counted once written: the account never runs ahead of the bag
                account(data)
            self.received[topic] += 1
            self.last_receive = time.monotonic()

        return on_message

    def publish_progress(self, closed: bool = False) -> None:
        """Publish ``/recorder/status`` if it changed since the last one (always with ``closed``)."""
        pr = self.progress
        confirmed = pr.confirmed_ns or 0
        barcodes = self.received.get(ROS.barcode_topic, 0)
        key = (confirmed, pr.tags, pr.statuses, barcodes, closed)
        if key == self._published_progress and not closed:
            return
        self._published_progress = key
        self._progress_pub.publish(RecorderStatus(stamp=ns_to_time(confirmed), tags_recorded=pr.tags,
                                                  tags_published=pr.tags_published,
                                                  statuses_recorded=pr.statuses, barcodes_recorded=barcodes,
                                                  closed=closed))

    def _add_topic(self, topic: str) -> None:
        typ, own_qos = self._types[topic]
        offered = []
        try:
            infos = self.get_publishers_info_by_topic(topic)
        except Exception:
            infos = []
        for info in infos:
            q = qos_to_rosbags(info.qos_profile)
            if q not in offered:
                offered.append(q)
        self.writer.add_topic(topic, typ, offered_qos=offered or [qos_to_rosbags(own_qos)])

    def flush(self) -> None:
        """Write the pending chunk to the file (called every ``flush_period`` s)."""
        if not self._closed:
            self.writer.flush()

    def close(self) -> None:
        """Close the bag (MCAP summary + metadata.yaml); later messages are ignored."""
        if self._closed:
            return
        self._closed = True
        path = self.writer.close()
        self.get_logger().info(f"closed {path}: " + ", ".join(f"{t} {n}" for t, n in self.received.items()))
        pr = self.progress
        if pr.tracker.last_status is not None and not pr.caught_up():
            self.get_logger().warning(
                f"{path} is short: {pr.tags} tags written, its last /swarm/status counts {pr.tags_published}; "
                f"it holds every tag only through sim t {(pr.confirmed_ns or 0) / 1e9:.3f} s")
        try:
            self.publish_progress(closed=True)
        except Exception:  # the context may already be shut down (a signal at teardown)
            pass

    def drain(self, executor, *, max_s: float = 10.0) -> None:
        """Serve callbacks until ``drain_s`` wall s pass without a message (or ``max_s``)."""
        end = time.monotonic() + max_s
        quiet_from = time.monotonic()
        seen = sum(self.received.values())
        while time.monotonic() < end and self.context.ok():
            executor.spin_once(timeout_sec=0.02)
            n = sum(self.received.values())
            if n != seen:
                seen, quiet_from = n, time.monotonic()
            elif time.monotonic() - quiet_from >= self.drain_s:
                break

    def destroy_node(self) -> None:
        self.close()
        super().destroy_node()


def main(args=None) -> int:
    """``recorder`` console script: ``recorder [BAGDIR] [--ros-args -p bag:=BAGDIR ...]``.

    Records until SIGINT/SIGTERM, then drains, closes the bag and exits 0 (``node_main``: a bad parameter
    or an existing bag is one line and exit 2).
    """
    import sys

    import rclpy
    from rclpy.utilities import remove_ros_args

    from swarm_topo_ros.bag.writer import BagWriteError
    from swarm_topo_ros.fastdds_profile import ensure_profile
    from swarm_topo_ros.nodes.node_main import node_main

    # like the base station: without it a reader holds at most Fast DDS's default 5000 unread
    # samples, and a recorder that fell behind under load lost tags of a Table II bag
    # (65,335 of 82,984 in a loaded test run)
    ensure_profile()
    argv = sys.argv if args is None else args
    rest = remove_ros_args(argv)[1:]
    overrides = [Parameter("bag", Parameter.Type.STRING, rest[0])] if rest else None

    def make() -> RecorderNode:
        try:
            return RecorderNode(parameter_overrides=overrides)
        except BagWriteError as exc:  # an existing bag, an unwritable directory: say why, no traceback
            raise ValueError(str(exc)) from None

    def spin(node, executor, stop) -> int:
        while not stop() and rclpy.ok():
            executor.spin_once(timeout_sec=0.2)
        node.get_logger().info(f"signal {stop.signum}: draining and closing the bag")
        node.drain(executor)
        node.close()
        return 0

    return node_main("recorder", make, spin, argv)


if __name__ == "__main__":
    raise SystemExit(main())
