"""Isolated ROS graphs for the controller and launcher tests.

Domain ids 161..230 (the node tests use 10..100), derived from the pid and a
counter; discovery on localhost only; logs under the test's tmp_path.  (No
conftest.py here: test/nodes/ imports its own ``conftest`` by name.)
"""
from __future__ import annotations

import itertools
import os
import time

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


def spin_until(executor, predicate, timeout: float = 10.0, step: float = 0.01) -> bool:
    """Spin ``executor`` until ``predicate()`` or ``timeout`` wall s."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        executor.spin_once(timeout_sec=step)
    return bool(predicate())


def spin_for(executor, seconds: float) -> None:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        executor.spin_once(timeout_sec=0.01)
