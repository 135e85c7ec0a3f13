"""Cost of publishing one encounter tag: an EncounterTag object against its CDR bytes (issue 21).

    .venv/bin/python bench/bench_tag_publish.py [--tags 20000] [--repeat 3]

One rclpy publisher on ``/encounter_tags`` (the biobots' QoS), no subscriber
matched, so the numbers are the Python side of a publish (message object,
conversion, serialization) and rmw's write without delivery.  Also checks
that ``protocol.tag_cdr.encode_tag`` gives rclpy's own bytes.  Prints one
line per repeat, microseconds per tag.
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--tags", type=int, default=20000)
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args(argv)
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    import rclpy
    from builtin_interfaces.msg import Time
    from rclpy.serialization import serialize_message

    from swarm_topo_msgs.msg import EncounterTag
    from swarm_topo_ros.defaults import ROS
    from swarm_topo_ros.nodes.qos import tag_qos
    from swarm_topo_ros.protocol.tag_cdr import encode_tag

    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=90 + os.getpid() % 10)
    node = rclpy.create_node("bench_tag_publish", context=ctx)
    pub = node.create_publisher(EncounterTag, ROS.tag_topic, tag_qos())
    assert serialize_message(EncounterTag(stamp=Time(sec=12, nanosec=3), observer=4, observed=5)) == encode_tag(12, 3, 4, 5)
    n = a.tags
    for _ in range(a.repeat):
        tic = time.perf_counter()
        for k in range(n):
            pub.publish(EncounterTag(stamp=Time(sec=12, nanosec=k), observer=3, observed=9))
        obj = (time.perf_counter() - tic) / n * 1e6
        tic = time.perf_counter()
        for k in range(n):
            pub.publish(encode_tag(12, k, 3, 9))
        raw = (time.perf_counter() - tic) / n * 1e6
        print(f"EncounterTag object {obj:.1f} us a tag, CDR bytes {raw:.1f} us a tag")
    node.destroy_node()
    rclpy.try_shutdown(context=ctx)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
