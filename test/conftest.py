"""Isolated in-process ROS graphs for the node tests.

Every test gets its own ``rclpy.Context`` on a domain id no other test of
this run (and, with high probability, no other run on the machine) uses,
discovery limited to localhost and logs under ``tmp_path``.
"""
from __future__ import annotations

import itertools
import os

import pytest

rclpy = pytest.importorskip("rclpy")
pytest.importorskip("swarm_topo_msgs.msg")

from rclpy.experimental import EventsExecutor  # noqa: E402

_counter = itertools.count()
#: Domain ids handed out (10..100: valid for Fast DDS ports, clear of the default 0).
DOMAIN_LO, DOMAIN_HI = 10, 100


def next_domain_id() -> int:
    """A domain id derived from the pid and a counter, unique within this process."""
    span = DOMAIN_HI - DOMAIN_LO + 1
    return DOMAIN_LO + (os.getpid() * 7 + next(_counter)) % span


def make_context(log_dir) -> "rclpy.Context":
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    os.environ.setdefault("ROS_LOG_DIR", str(log_dir))
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=next_domain_id())
    return ctx


@pytest.fixture
def ros_context(tmp_path):
    """A fresh rclpy context on its own domain (shut down after the test)."""
    ctx = make_context(tmp_path / "ros_log")
    yield ctx
    rclpy.try_shutdown(context=ctx)


@pytest.fixture
def executor(ros_context):
    """An EventsExecutor on ``ros_context``."""
    ex = EventsExecutor(context=ros_context)
    yield ex
    ex.shutdown()
