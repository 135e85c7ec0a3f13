"""The start-up timing file a node writes for the launcher (``timing_file`` parameter; ``launch/timing.py`` reads it).

One JSON object: ``clock`` (always ``CLOCK_MONOTONIC``: every time in it is a
``time.monotonic()`` reading, s, comparable across the processes of one host),
``node`` (its name), and the node's own fields.
"""
from __future__ import annotations

import json
from pathlib import Path

from rclpy.node import Node

__all__ = ["write_timing_file"]


def write_timing_file(path: str, node: Node, fields: dict) -> bool:
    """Write ``fields`` for ``node`` to ``path`` ("" = none); a failure is logged, never raised (a report must
    not stop the run).  True if written."""
    if not path:
        return False
    try:
        Path(path).write_text(json.dumps({"clock": "CLOCK_MONOTONIC", "node": node.get_name(), **fields}))
        return True
    except OSError as exc:
        node.get_logger().warning(f"cannot write timing_file {path}: {exc}")
        return False
