"""A test double of the recorder process: the real recorder node, whose bag writer sleeps on every tag.

``python test/slow_recorder.py DELAY_S BAG [--ros-args ...]``: the recorder of
``swarm_topo_ros.nodes.recorder.main`` with ``BagWriter.write`` slowed by
``DELAY_S`` wall s per ``/encounter_tags`` message, so that it lags the swarm
whatever the machine's load (``test/nodes/test_recorder_lag.py``).
"""
from __future__ import annotations

import sys
import time


def main() -> int:
    from swarm_topo_ros.bag.writer import BagWriter
    from swarm_topo_ros.defaults import ROS
    from swarm_topo_ros.nodes import recorder

    delay = float(sys.argv.pop(1))
    write = BagWriter.write

    def slow_write(self, topic, log_time_ns, data):
        if topic == ROS.tag_topic:
            time.sleep(delay)
        return write(self, topic, log_time_ns, data)

    BagWriter.write = slow_write  # type: ignore[method-assign]
    return recorder.main()


if __name__ == "__main__":
    raise SystemExit(main())
