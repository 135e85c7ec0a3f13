"""Isolated ROS graphs for the controller and launcher tests.

Domain ids 161..230 (the node tests use 10..100), derived from the pid and a
counter; discovery on localhost only; logs under the test's tmp_path.  (No
conftest.py here: test/nodes/ imports its own ``conftest`` by name.)
"""
from __future__ import annotations

import itertools
import os
import sys
from pathlib import Path

# the spinning helpers are the node tests' (test/nodes/_ros_helpers.py)
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "nodes"))
from _ros_helpers import spin_for, spin_until  # noqa: E402,F401

_counter = itertools.count()
DOMAIN_LO, DOMAIN_HI = 161, 230


def next_domain_id() -> int:
    span = DOMAIN_HI - DOMAIN_LO + 1
    return DOMAIN_LO + (os.getpid() * 11 + next(_counter)) % span


def make_context(log_dir):
    import rclpy

    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    os.environ.setdefault("ROS_LOG_DIR", str(log_dir))
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=next_domain_id())
    return ctx


