"""The base station's estimates in a worker process: the same barcodes, and a worker that dies is named
in an error and replaced by computing in the node's own thread (no barcode is lost)."""
from __future__ import annotations

import dataclasses
import os
import signal

import pytest

pytest.importorskip("swarm_topo_msgs.msg")

from rclpy.parameter import Parameter

from swarm_topo_ros.nodes.base_station import BaseStationNode
from swarm_topo_ros.protocol.barcode_schedule import BarcodeJob
from swarm_topo_ros.protocol.estimate_pool import EstimatePool
from swarm_topo_ros.protocol.estimator import InProcessEstimator
from swarm_topo_ros.topology.synthetic import random_walk_stream

JOB = BarcodeJob(100.0, 60.0, "", "NM", False)
LATER = BarcodeJob(110.0, 70.0, "", "NM", False)


def _fill(bs: BaseStationNode) -> None:
    ev = random_walk_stream(n_agents=120, box=600.0, duration=120.0)
    for t, a, b in zip(ev.t, ev.a, ev.b):
        bs.store.add_one(int(round(float(t) * 1e9)), int(a), int(b))


def _station(ctx, in_process: bool) -> BaseStationNode:
    """A station whose estimate thread is idle: the test computes with ``compute_now``, as that thread does."""
    return BaseStationNode(context=ctx, parameter_overrides=[Parameter("compute_in_process", value=in_process)])


def test_worker_process_gives_the_thread_s_barcode(ros_context):
    here, there = _station(ros_context, False), _station(ros_context, True)
    try:
        assert isinstance(here.estimator, InProcessEstimator) and isinstance(there.estimator, EstimatePool)
        for bs in (here, there):
            _fill(bs)
            bs.compute_now(JOB)
        a, b = here.barcodes[-1], there.barcodes[-1]
        assert list(a.betti) == list(b.betti) and a.verdict == b.verdict and a.confidence == b.confidence
        assert [(x.dimension, x.birth, x.death) for x in a.intervals] == \
            [(x.dimension, x.birth, x.death) for x in b.intervals]
    finally:
        here.destroy_node()
        there.destroy_node()


class _Log:
    """Records the node's log calls (rclpy loggers write to stderr, out of pytest's reach)."""

    def __init__(self) -> None:
        self.lines: dict[str, list[str]] = {"info": [], "warning": [], "error": []}

    def __getattr__(self, level: str):
        return lambda msg, **_: self.lines[level].append(msg)


def test_a_dead_worker_is_reported_and_the_node_computes_on(ros_context, monkeypatch):
    bs = _station(ros_context, True)
    log = _Log()
    monkeypatch.setattr(bs, "get_logger", lambda: log)
    errors = log.lines["error"]
    try:
        _fill(bs)
        bs.compute_now(JOB)
        assert isinstance(bs.estimator, EstimatePool)
        pid = bs.estimator.pids[0]
        os.kill(pid, signal.SIGKILL)
        bs.compute_now(dataclasses.replace(JOB, phase_end=True))  # the same window: the estimate just computed
        assert len(bs.barcodes) == 2 and list(bs.barcodes[0].betti) == list(bs.barcodes[1].betti)
        assert isinstance(bs.estimator, EstimatePool) and not errors
        bs.compute_now(LATER)  # a new window: the dead worker is found, and the node computes it itself
        assert len(bs.barcodes) == 3 and bs.barcodes[2].window_end == pytest.approx(LATER.t_end)
        assert isinstance(bs.estimator, InProcessEstimator)
        assert len(errors) == 1 and f"died (pid {pid} exit code -9)" in errors[0]
        assert "computed in this process from now on" in errors[0]
    finally:
        bs.destroy_node()
