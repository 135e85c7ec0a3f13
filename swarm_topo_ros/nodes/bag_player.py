"""The nodes of ``swarm-topo replay``: :class:`BagPlayer` (recorded messages out, barcodes in) and
:class:`CountingBaseStation` (the base station, counting what it has taken, for the player's flow control).

The player publishes each recorded message as the CDR bytes the recorder
stored (no decode / re-encode) on its topic, with the contract's QoS
(``nodes/qos.py``), and keeps every ``Barcode`` it receives.  Pacing and
flow control are the caller's (``cli/replay.py``); neither node has a
``main()``: they live only inside the replay.
"""
from __future__ import annotations

from collections.abc import Iterable

from rclpy.context import Context
from rclpy.node import Node
from rosgraph_msgs.msg import Clock

from swarm_topo_msgs.msg import Barcode, ControllerPhase, EncounterTag, SwarmStatus
from swarm_topo_ros.defaults import ROS
from swarm_topo_ros.nodes.base_station import BaseStationNode
from swarm_topo_ros.nodes.qos import barcode_qos, clock_qos, phase_qos, status_qos, tag_qos
from swarm_topo_ros.protocol.tag_cdr import current_tag_cdr

__all__ = ["PLAYED_TOPICS", "BagPlayer", "CountingBaseStation"]

#: The topics a replay publishes besides the tags (what a base station takes, and the clock).
PLAYED_TOPICS = (ROS.status_topic, ROS.clock_topic, ROS.phase_topic)


class BagPlayer(Node):
    """Publishes recorded messages on ``tag_topics`` (the bag's: ``/encounter_tags`` or every shard,
    ``protocol/tag_shards.py``) and :data:`PLAYED_TOPICS`; collects ``/barcodes``.

    Attributes:
        barcodes: every ``Barcode`` received, in arrival order.
    """

    def __init__(self, *, context: Context | None = None, tag_topics: Iterable[str] = (ROS.tag_topic,)) -> None:
        super().__init__("bag_player", context=context, start_parameter_services=False)
        self._tag_topics = frozenset(tag_topics)
        self._pubs = {t: self.create_publisher(EncounterTag, t, tag_qos()) for t in sorted(self._tag_topics)}
        self._pubs |= {ROS.status_topic: self.create_publisher(SwarmStatus, ROS.status_topic, status_qos()),
                      ROS.clock_topic: self.create_publisher(Clock, ROS.clock_topic, clock_qos()),
                      ROS.phase_topic: self.create_publisher(ControllerPhase, ROS.phase_topic, phase_qos())}
        self.barcodes: list[Barcode] = []
        self.create_subscription(Barcode, ROS.barcode_topic, self.barcodes.append, barcode_qos())

    @property
    def tag_topics(self) -> frozenset[str]:
        """The tag topics it publishes."""
        return self._tag_topics

    def play(self, topic: str, data: bytes) -> None:
        """Publish one recorded message of ``topic`` (a tag topic or one of :data:`PLAYED_TOPICS`): its CDR bytes,
        untouched (a tag recorded before ``EncounterTag.mac`` existed gets its 16 zero bytes:
        ``protocol.tag_cdr.current_tag_cdr``)."""
        self._pubs[topic].publish(current_tag_cdr(data) if topic in self._tag_topics else data)

    def matched(self, topics: Iterable[str]) -> bool:
        """True once every topic of ``topics`` but the clock has a subscriber (the volatile topics lose
        what is published before)."""
        return all(self._pubs[t].get_subscription_count() >= 1 for t in topics if t != ROS.clock_topic)


class CountingBaseStation(BaseStationNode):
    """The base station (same node, same parameters as in a run), counting the messages it has taken.

    Attributes:
        statuses_taken, phases_taken: messages taken so far (tags: ``tags_received``).
    """

    statuses_taken = 0
    phases_taken = 0

    def ingest_status(self, msg: SwarmStatus) -> None:
        super().ingest_status(msg)
        self.statuses_taken += 1

    def ingest_phase(self, msg: ControllerPhase) -> None:
        super().ingest_phase(msg)
        self.phases_taken += 1

    def taken(self) -> dict[str, int]:
        """Messages taken so far: ``{"tags": n, "status": n, "phase": n}``."""
        return {"tags": self.tags_received, "status": self.statuses_taken, "phase": self.phases_taken}
