"""The launcher's run monitor: when a recorded run's bag counts as caught up (messages fed in, no spin)."""
from __future__ import annotations

import pytest

rclpy = pytest.importorskip("rclpy")
pytest.importorskip("swarm_topo_msgs.msg")
from ros_support import make_context

from swarm_topo_msgs.msg import Barcode, RecorderStatus, SwarmStatus
from swarm_topo_ros.nodes.convert import ns_to_time
from swarm_topo_ros.nodes.run_monitor import RunMonitorNode

S = 1_000_000_000


def test_the_bag_is_caught_up_only_with_every_tag_and_every_barcode_the_monitor_received(tmp_path):
    ctx = make_context(tmp_path / "ros_log")
    mon = RunMonitorNode(context=ctx)
    try:
        mon._on_status(SwarmStatus(stamp=ns_to_time(20 * S), tags_published=152, n_agents=20, hold_until=0.0))
        for end in (10.0, 20.0, 20.0):
            mon._on_barcode(Barcode(window_start=0.0, window_end=end, phase_end=end == 20.0))
        assert mon.n_barcodes == 3
        assert not mon.recorder_caught_up()  # no /recorder/status yet

        # every tag, no barcode: the recorder's /barcodes reader had not matched the base station's writer
        mon._on_recorder(RecorderStatus(stamp=ns_to_time(20 * S), tags_recorded=152, tags_published=152,
                                        statuses_recorded=200, barcodes_recorded=0))
        assert not mon.recorder_caught_up()
        assert "0 of 3 barcodes" in mon.recorder_line()

        mon._on_recorder(RecorderStatus(stamp=ns_to_time(20 * S), tags_recorded=152, tags_published=152,
                                        statuses_recorded=200, barcodes_recorded=3))
        assert mon.recorder_caught_up()

        # a tag short: not caught up, whatever the barcodes
        mon._on_status(SwarmStatus(stamp=ns_to_time(20 * S), tags_published=153, n_agents=20, hold_until=0.0))
        assert not mon.recorder_caught_up()
        assert "152 of 153 tags" in mon.recorder_line()
    finally:
        mon.destroy_node()
        rclpy.try_shutdown(context=ctx)


def test_periodic_barcodes_are_tallied_per_phase_with_those_that_split_the_free_space(tmp_path):
    ctx = make_context(tmp_path / "ros_log")
    mon = RunMonitorNode(context=ctx)
    try:
        for end, phase, betti, phase_end in ((10.0, "1", [1, 0], False), (20.0, "1", [2, 0], False),
                                             (20.0, "1", [2, 0], True), (30.0, "2", [3, 1], False),
                                             (40.0, "2", [1, 1], False), (50.0, "", [2, 0], False)):
            mon._on_barcode(Barcode(window_start=0.0, window_end=end, phase=phase, betti=betti, phase_end=phase_end))
        # the phase-end barcode repeats a periodic one and is not counted; one without a phase is not either
        assert mon.periodic == {"1": [2, 1], "2": [2, 1]} and mon.n_barcodes == 6
    finally:
        mon.destroy_node()
        rclpy.try_shutdown(context=ctx)
