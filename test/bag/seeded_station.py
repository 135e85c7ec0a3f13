"""A base station seeded from a bag: the proposed 4-line change to nodes/base_station.py, as a subclass.

Run: python seeded_station.py BAG --ros-args -p window:=30.0 ...
"""
from __future__ import annotations

import sys
import time

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.utilities import remove_ros_args

from swarm_topo_ros.bag.seed import seed_base_station
from swarm_topo_ros.nodes.base_station import BaseStationNode


class SeededStation(BaseStationNode):
    def __init__(self, bag: str, **kw) -> None:
        self._is_duplicate = None
        subscribed_ns = time.time_ns()
        super().__init__(**kw)
        self._is_duplicate = seed_base_station(self, bag, subscribed_ns=subscribed_ns)

    def _on_tag(self, msg) -> None:
        if self._is_duplicate is not None and self._is_duplicate(msg):
            return
        super()._on_tag(msg)


def main() -> int:
    bag = remove_ros_args(sys.argv)[1]
    rclpy.init(args=sys.argv)
    node = SeededStation(bag)
    ex = EventsExecutor()
    ex.add_node(node)
    try:
        while rclpy.ok():
            ex.spin_once(timeout_sec=0.2)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
