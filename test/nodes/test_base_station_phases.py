"""The base station with a controller expected (``expect_controller``): tags confirmed before the controller's
first phase message arrived give no phase-less barcode; the first barcodes come with their phase."""
from __future__ import annotations

import math

import pytest

pytest.importorskip("swarm_topo_msgs.msg")

from builtin_interfaces.msg import Time
from rclpy.parameter import Parameter

from swarm_topo_msgs.msg import ControllerPhase, EncounterTag, SwarmStatus
from swarm_topo_ros.nodes.base_station import BaseStationNode
from swarm_topo_ros.topology.synthetic import random_walk_stream

N_AGENTS = 60


def _feed_20_s(bs: BaseStationNode) -> None:
    """Statuses at 0 and 20 s and both tags of every encounter in between: sim time 20 s confirmed."""
    ev = random_walk_stream(n_agents=N_AGENTS, box=500.0, duration=20.0)
    ev = ev.take(ev.t > 0)  # sim time 0 is confirmed by the first status: a tag stamped then would come too late
    bs.ingest_status(SwarmStatus(stamp=Time(sec=0), tags_published=0, n_agents=N_AGENTS, hold_until=math.inf))
    for t, a, b in zip(ev.t, ev.a, ev.b):
        ns = int(round(float(t) * 1e9))
        stamp = Time(sec=ns // 10**9, nanosec=ns % 10**9)
        for i, j in ((a, b), (b, a)):
            bs.ingest_tag(EncounterTag(stamp=stamp, observer=int(i), observed=int(j)))
    bs.ingest_status(SwarmStatus(stamp=Time(sec=20), tags_published=2 * len(ev), n_agents=N_AGENTS,
                                 hold_until=math.inf))
    assert bs.tracker.confirmed == pytest.approx(20.0)


@pytest.mark.parametrize("expect", [False, True])
def test_the_first_barcodes_wait_for_the_first_phase_only_when_a_controller_is_expected(ros_context, expect):
    bs = BaseStationNode(context=ros_context, parameter_overrides=[
        Parameter("compute_in_thread", value=False), Parameter("expect_controller", value=expect)])
    try:
        _feed_20_s(bs)
        if not expect:  # the behaviour without a controller: barcodes at once, with no phase
            assert [(b.header.stamp.sec, b.phase) for b in bs.barcodes] == [(10, ""), (20, "")]
            return
        assert list(bs.barcodes) == []  # the phase message has not come: nothing published yet
        bs.ingest_phase(ControllerPhase(index=0, name="I", motion="RW", tau_exit=0.0, t_start=0.0, t_end=40.0))
        assert [(b.header.stamp.sec, b.phase, b.motion) for b in bs.barcodes] == [(10, "I", "RW"), (20, "I", "RW")]
    finally:
        bs.destroy_node()
