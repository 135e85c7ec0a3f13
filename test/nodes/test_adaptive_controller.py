"""The adaptive controller node in one process: real biobot nodes, fake barcodes published by the test."""
from __future__ import annotations

import math
import subprocess
import sys
import time

import pytest

rclpy = pytest.importorskip("rclpy")
pytest.importorskip("swarm_topo_msgs.msg")

from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from ros_support import make_context, next_domain_id, ros_env, spin_for, spin_until

from swarm_topo_msgs.msg import Barcode, ControllerPhase
from swarm_topo_ros.control.adaptive import AdaptiveParams
from swarm_topo_ros.defaults import ROS, TAU_EXIT_NM
from swarm_topo_ros.nodes.adaptive_controller import AdaptiveControllerNode
from swarm_topo_ros.nodes.biobot import BiobotNode
from swarm_topo_ros.nodes.convert import seconds_to_time
from swarm_topo_ros.nodes.qos import barcode_qos, phase_qos
from swarm_topo_ros.sim.arena import load_arena
from swarm_topo_ros.sim.motion import Swarm

# a phase ends at its 2nd barcode (max_phase), the run at 60 s (max_duration)
FAST = {"adaptive.min_phase": 10, "adaptive.max_phase": 20.0, "adaptive.stable_updates": 2,
        "adaptive.max_duration": 60.0}


@pytest.fixture
def ctx(tmp_path):
    c = make_context(tmp_path / "ros_log")
    yield c
    rclpy.try_shutdown(context=c)


class Harness:
    def __init__(self, ctx, n_bots=3, **params):
        self.ex = EventsExecutor(context=ctx)
        self.swarm = Swarm(load_arena("d1"), n_bots, seed=1)
        self.bots = [BiobotNode(self.swarm, i, context=ctx) for i in range(n_bots)]
        self.probe = Node("probe", context=ctx, enable_rosout=False)
        self.barcode_pub = self.probe.create_publisher(Barcode, ROS.barcode_topic, barcode_qos())
        self.phases: list[ControllerPhase] = []
        self.probe.create_subscription(ControllerPhase, ROS.phase_topic, self.phases.append, phase_qos())
        params.setdefault("biobots", [b.get_name() for b in self.bots])
        self.ctl = AdaptiveControllerNode(context=ctx, parameter_overrides=[Parameter(k, value=v)
                                                                            for k, v in params.items()])
        for n in (self.probe, self.ctl, *self.bots):
            self.ex.add_node(n)

    def barcode(self, t, phase, betti=(1, 0), n_events=100, window=10.0, phase_end=False):
        self.barcode_pub.publish(Barcode(header=self._stamp(t), window_start=t - window, window_end=float(t),
                                         n_events_window=n_events, betti=list(betti), phase=phase,
                                         phase_end=phase_end))

    @staticmethod
    def _stamp(t):
        from std_msgs.msg import Header
        return Header(stamp=seconds_to_time(t))

    def wait(self, pred, timeout=15.0):
        return spin_until(self.ex, pred, timeout)

    def last(self):
        m = self.phases[-1]
        return (m.index, m.name, m.motion, m.t_start, m.t_end, m.finished)


def test_adaptive_node_extends_switches_and_finishes_on_barcodes(ctx):
    h = Harness(ctx, **FAST)
    h.swarm.tau_exit[:] = 1.0  # not NM: phase 1 must set it
    assert h.ctl.params == AdaptiveParams(min_phase=10.0, max_phase=20.0, stable_updates=2, max_duration=60.0)
    assert h.ctl.get_parameter("adaptive.sequence").value == ["NM", "WF", "RW", "WF"]
    assert h.ctl.get_parameter("mode").value == "adaptive"

    assert h.wait(lambda: len(h.phases) >= 1), "phase 1 never published"
    assert h.last() == (0, "1", "NM", 0.0, 10.0, False)  # provisional end: the next decision time
    assert list(h.swarm.tau_exit) == [TAU_EXIT_NM] * 3 and h.phases[-1].n_switched == 3

    # not the awaited barcode: a phase-end one, one for another time; nothing happens
    h.barcode(10.0, "1", phase_end=True)
    h.barcode(5.0, "1")
    spin_for(h.ex, 0.3)
    assert len(h.phases) == 1 and h.ctl.awaiting == 10.0

    h.barcode(10.0, "1")  # age 10 s, one barcode: the phase goes on, its end is extended
    assert h.wait(lambda: len(h.phases) >= 2)
    assert h.last() == (0, "1", "NM", 0.0, 20.0, False)
    h.barcode(20.0, "1", n_events=300, window=20.0)  # max_phase: ends; WF next
    assert h.wait(lambda: len(h.phases) >= 3)
    assert h.last() == (1, "2", "WF", 20.0, 30.0, False)
    assert all(math.isinf(x) for x in h.swarm.tau_exit)
    assert all(math.isinf(b.get_parameter("tau_exit").value) for b in h.bots)
    assert h.phases[-1].n_switched == 3 and h.phases[-1].n_failed == 0

    h.barcode(30.0, "2", betti=(1, 1))
    assert h.wait(lambda: len(h.phases) >= 4) and h.last()[4] == 40.0
    h.barcode(40.0, "2", betti=(1, 1))
    assert h.wait(lambda: len(h.phases) >= 5)
    assert h.last() == (2, "3", "RW", 40.0, 50.0, False) and list(h.swarm.tau_exit) == [0.0] * 3

    h.barcode(50.0, "3", betti=(1, 0))
    assert h.wait(lambda: len(h.phases) >= 6)
    h.barcode(60.0, "3", betti=(1, 0))  # max_duration: the run is over
    assert h.wait(lambda: h.phases[-1].finished)
    assert h.last() == (2, "3", "RW", 40.0, 60.0, True) and h.ctl.finished
    assert [(r.name, r.motion, r.t_start, r.t_end, r.betti) for r in h.ctl.records] == [
        ("1", "NM", 0.0, 20.0, (1, 0)), ("2", "WF", 20.0, 40.0, (1, 1)), ("3", "RW", 40.0, 60.0, (1, 0))]
    assert h.ctl.error is None
    h.ex.shutdown()


def test_a_missing_barcode_is_a_clear_error(ctx):
    h = Harness(ctx, decision_timeout=1.0, **FAST)
    assert h.wait(lambda: len(h.phases) >= 1)
    t0 = time.monotonic()
    assert h.wait(lambda: h.ctl.error is not None, timeout=10.0)
    assert 0.8 < time.monotonic() - t0 < 5.0
    assert isinstance(h.ctl.error, TimeoutError)
    assert "no barcode for the decision at sim t = 10 s (phase 1) within 1 wall s" in str(h.ctl.error)
    h.ex.shutdown()


def test_a_barcode_of_another_phase_is_an_error(ctx):
    h = Harness(ctx, **FAST)
    assert h.wait(lambda: len(h.phases) >= 1)
    h.barcode(10.0, "II")
    assert h.wait(lambda: h.ctl.error is not None)
    assert "belongs to phase 'II', not to the current phase '1'" in str(h.ctl.error)
    h.ex.shutdown()


def test_parameters_come_from_the_dataclass_and_are_checked(ctx):
    ctl = AdaptiveControllerNode(context=ctx, parameter_overrides=[
        Parameter("agents", value=2), Parameter("adaptive.sequence", value=["RW", "WF"])])
    assert ctl.params.sequence == ("RW", "WF") and ctl.policy.motion() == "RW"
    names = {f"adaptive.{n}" for n in ctl.get_parameters_by_prefix("adaptive")}
    import dataclasses
    assert names == {f"adaptive.{f.name}" for f in dataclasses.fields(AdaptiveParams)}
    assert ctl.get_parameter("adaptive.min_phase").value == AdaptiveParams().min_phase
    ctl.destroy_node()
    with pytest.raises(ValueError, match=r"adaptive.stable_updates: expected int"):
        AdaptiveControllerNode(context=ctx, parameter_overrides=[
            Parameter("agents", value=2), Parameter("adaptive.stable_updates", value=2.5)])
    with pytest.raises(ValueError, match=r"unknown motion\(s\) \['FLY'\]"):
        AdaptiveControllerNode(context=ctx, parameter_overrides=[
            Parameter("agents", value=2), Parameter("adaptive.sequence", value=["NM", "FLY"])])


def test_console_script_exits_nonzero_when_no_barcode_comes(tmp_path):
    env = ros_env(tmp_path, next_domain_id())
    tic = time.monotonic()
    r = subprocess.run([sys.executable, "-m", "swarm_topo_ros.nodes.adaptive_controller", "--ros-args",
                        "-p", "agents:=1", "-p", "startup_timeout:=0.5", "-p", "switch_timeout:=0.5",
                        "-p", "decision_timeout:=1.0"], env=env, capture_output=True, text=True, timeout=60)
    assert r.returncode == 1, r.stdout + r.stderr
    assert "no barcode for the decision at sim t = 10 s" in r.stdout + r.stderr
    assert time.monotonic() - tic < 30
