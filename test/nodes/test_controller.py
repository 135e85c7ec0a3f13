"""The controller node in one process: real biobot nodes, /clock driven by the test."""
from __future__ import annotations

import math

import pytest

rclpy = pytest.importorskip("rclpy")
pytest.importorskip("swarm_topo_msgs.msg")

from rcl_interfaces.msg import SetParametersResult
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from ros_support import make_context, spin_for, spin_until
from rosgraph_msgs.msg import Clock

from swarm_topo_msgs.msg import ControllerPhase
from swarm_topo_ros.defaults import ROS, TAU_EXIT_NM, Phase, biobot_name
from swarm_topo_ros.nodes.biobot import BiobotNode
from swarm_topo_ros.nodes.controller import ControllerNode
from swarm_topo_ros.nodes.convert import seconds_to_time, time_to_seconds
from swarm_topo_ros.nodes.qos import clock_qos, phase_qos
from swarm_topo_ros.sim.arena import load_arena
from swarm_topo_ros.sim.motion import Swarm

SCHEDULE = (Phase("A", "NM", 0.0, 2.0), Phase("B", "WF", 2.0, 5.0), Phase("C", "RW", 5.0, 6.0))


@pytest.fixture
def ctx(tmp_path):
    c = make_context(tmp_path / "ros_log")
    yield c
    rclpy.try_shutdown(context=c)


class RefusingBiobot(Node):
    """A biobot whose actuator is broken: it refuses every tau_exit change."""

    def __init__(self, name, context):
        super().__init__(name, context=context, enable_rosout=False)
        self.declare_parameter("tau_exit", TAU_EXIT_NM)
        self.add_on_set_parameters_callback(
            lambda ps: SetParametersResult(successful=False, reason="actuator broken"))


class Harness:
    def __init__(self, ctx, biobot_names, **params):
        self.ex = EventsExecutor(context=ctx)
        self.probe = Node("probe", context=ctx, enable_rosout=False)
        self.clock_pub = self.probe.create_publisher(Clock, ROS.clock_topic, clock_qos())
        self.phases: list[ControllerPhase] = []
        self.probe.create_subscription(ControllerPhase, ROS.phase_topic, self.phases.append, phase_qos())
        params.setdefault("biobots", list(biobot_names))
        self.ctl = ControllerNode(context=ctx, phases=SCHEDULE,
                                  parameter_overrides=[Parameter(k, value=v) for k, v in params.items()])
        for n in (self.probe, self.ctl):
            self.ex.add_node(n)

    def add(self, *nodes):
        for n in nodes:
            self.ex.add_node(n)

    def clock(self, t):
        self.clock_pub.publish(Clock(clock=seconds_to_time(t)))

    def wait_phase(self, index, finished=False, timeout=15.0):
        return spin_until(self.ex, lambda: any(m.index == index and m.finished == finished for m in self.phases),
                          timeout)


def test_schedule_switches_every_biobot_at_the_scheduled_sim_times(ctx):
    swarm = Swarm(load_arena("d1"), 6, seed=1)
    bots = [BiobotNode(swarm, i, context=ctx) for i in range(swarm.n)]
    h = Harness(ctx, [b.get_name() for b in bots])
    h.add(*bots)
    swarm.tau_exit[:] = 1.0  # not NM: phase A must set it
    assert h.wait_phase(0), "phase A never published"
    assert h.ctl.switcher.current == 0 and list(swarm.tau_exit) == [TAU_EXIT_NM] * 6
    a = h.phases[-1]
    assert (a.name, a.motion, a.n_switched, a.n_failed, a.finished) == ("A", "NM", 6, 0, False)
    assert a.t_start == 0.0 and a.t_end == 2.0 and a.tau_exit == TAU_EXIT_NM

    # before the end of A nothing changes
    for t in (0.5, 1.0, 1.9):
        h.clock(t)
    spin_for(h.ex, 0.3)
    assert h.ctl.switcher.current == 0 and len(h.phases) == 1 and list(swarm.tau_exit) == [TAU_EXIT_NM] * 6

    h.clock(2.0)
    assert h.wait_phase(1)
    b = h.phases[-1]
    assert (b.name, b.motion, b.n_switched, b.n_failed) == ("B", "WF", 6, 0)
    assert time_to_seconds(b.header.stamp) == 2.0 and b.t_start == 2.0 and math.isinf(b.tau_exit)
    assert all(math.isinf(x) for x in swarm.tau_exit)
    assert all(math.isinf(bot.get_parameter("tau_exit").value) for bot in bots)

    h.clock(4.0)
    spin_for(h.ex, 0.2)
    assert h.ctl.switcher.current == 1
    h.clock(5.0)
    assert h.wait_phase(2)
    assert h.phases[-1].name == "C" and list(swarm.tau_exit) == [0.0] * 6
    assert not any(m.finished for m in h.phases)

    h.clock(6.0)
    assert h.wait_phase(2, finished=True)
    fin = h.phases[-1]
    assert fin.name == "C" and fin.t_end == 6.0 and h.ctl.finished
    assert [m.index for m in h.phases] == [0, 1, 2, 2]
    assert [r.t_sim for r in h.ctl.switcher.results] == [0.0, 2.0, 5.0]
    # the phase history is transient local: a late subscriber still gets every message, the final one last
    late = []
    h.probe.create_subscription(ControllerPhase, ROS.phase_topic, late.append, phase_qos())
    assert spin_until(h.ex, lambda: len(late) == 4, 5.0)
    assert [m.index for m in late] == [0, 1, 2, 2] and late[-1].finished


def test_a_biobot_that_refuses_or_does_not_answer_is_counted_and_named(ctx):
    swarm = Swarm(load_arena("d1"), 3, seed=2)
    bots = [BiobotNode(swarm, i, context=ctx) for i in range(swarm.n)]
    broken = RefusingBiobot(biobot_name(3), ctx)
    names = [b.get_name() for b in bots] + [broken.get_name(), biobot_name(7)]  # biobot_007 does not exist
    h = Harness(ctx, names, startup_timeout=1.0, switch_timeout=1.5, request_timeout=0.3)
    h.add(*bots, broken)
    assert h.wait_phase(0, timeout=20.0)
    msg = h.phases[-1]
    assert (msg.n_switched, msg.n_failed) == (3, 2)
    res = h.ctl.switcher.results[-1]
    assert res.switched == ["biobot_000", "biobot_001", "biobot_002"]
    assert set(res.failed) == {"biobot_003", "biobot_007"}
    assert "refused: actuator broken" in res.failed["biobot_003"]
    assert "no answer within 1.5 s" in res.failed["biobot_007"]
    # the schedule goes on; the next phase tries every biobot again
    h.clock(2.0)
    assert h.wait_phase(1, timeout=20.0)
    assert (h.phases[-1].n_switched, h.phases[-1].n_failed) == (3, 2)
    assert all(math.isinf(x) for x in swarm.tau_exit)


def test_start_up_names_exactly_the_missing_biobots(ctx):
    """The start-up poll stops at the first biobot not up yet; at the deadline it looks at every one, so a
    missing biobot in the middle of the list does not make the ones after it count as missing."""
    swarm = Swarm(load_arena("d1"), 3, seed=2)
    bots = [BiobotNode(swarm, i, context=ctx) for i in (0, 2)]
    names = [biobot_name(0), biobot_name(1), biobot_name(2)]  # biobot_001 does not exist
    h = Harness(ctx, names, startup_timeout=1.0, switch_timeout=1.0, request_timeout=0.3)
    h.add(*bots)
    assert h.wait_phase(0, timeout=20.0)
    assert h.ctl.switcher.ready == {biobot_name(0), biobot_name(2)}
    res = h.ctl.switcher.results[-1]
    assert res.switched == [biobot_name(0), biobot_name(2)] and set(res.failed) == {biobot_name(1)}


def test_a_first_phase_the_biobots_were_created_with_needs_no_request_and_no_wait(ctx):
    """created_tau_exit: phase 0 (NM) is out before any biobot exists; the services are waited for before
    the first switch that changes the value, and the schedule goes on from there."""
    names = [biobot_name(i) for i in range(3)]
    h = Harness(ctx, names, created_tau_exit=TAU_EXIT_NM, startup_timeout=30.0, request_timeout=0.3)
    assert h.wait_phase(0, timeout=10.0)
    msg = h.phases[-1]
    assert (msg.n_switched, msg.n_failed) == (3, 0) and h.ctl.switcher.ready == frozenset()
    res = h.ctl.switcher.results[-1]
    assert res.switched == names and res.failed == {}
    swarm = Swarm(load_arena("d1"), 3, seed=2)
    h.clock(2.0)  # phase B is due before the biobots are up: it waits for their services
    assert not spin_until(h.ex, lambda: len(h.phases) > 1, 1.0)
    assert h.ctl.switcher.switching
    bots = [BiobotNode(swarm, i, context=ctx) for i in range(swarm.n)]
    h.add(*bots)
    assert h.wait_phase(1, timeout=20.0)
    assert (h.phases[-1].n_switched, h.phases[-1].n_failed) == (3, 0)
    assert all(math.isinf(x) for x in swarm.tau_exit)


def test_a_first_phase_of_another_value_than_the_creation_is_switched_as_before(ctx):
    swarm = Swarm(load_arena("d1"), 2, seed=1)
    bots = [BiobotNode(swarm, i, context=ctx) for i in range(swarm.n)]
    swarm.tau_exit[:] = 1.0
    h = Harness(ctx, [b.get_name() for b in bots], created_tau_exit=1.0)  # phase A is NM, not 1.0
    h.add(*bots)
    assert h.wait_phase(0, timeout=20.0)
    assert h.phases[-1].n_switched == 2 and list(swarm.tau_exit) == [TAU_EXIT_NM] * 2


def test_with_created_tau_exit_a_missing_biobot_is_named_and_fails_the_first_switch(ctx):
    swarm = Swarm(load_arena("d1"), 2, seed=3)
    bots = [BiobotNode(swarm, i, context=ctx) for i in range(swarm.n)]
    names = [b.get_name() for b in bots] + [biobot_name(5)]  # biobot_005 never exists
    h = Harness(ctx, names, created_tau_exit=TAU_EXIT_NM, startup_timeout=1.0, switch_timeout=1.0,
                request_timeout=0.3)
    h.add(*bots)
    assert h.wait_phase(0, timeout=10.0) and h.phases[-1].n_failed == 0
    h.clock(2.0)
    assert h.wait_phase(1, timeout=20.0)
    res = h.ctl.switcher.results[-1]
    assert res.switched == names[:2] and set(res.failed) == {biobot_name(5)}
    assert h.ctl.switcher.ready == frozenset(names[:2])


def test_biobots_from_agents_and_a_bad_configuration(ctx):
    ctl = ControllerNode(context=ctx, phases=SCHEDULE, parameter_overrides=[Parameter("agents", value=3)])
    assert ctl.cfg.biobots == ["biobot_000", "biobot_001", "biobot_002"]
    assert ctl.get_parameter("use_sim_time").value is True
    ctl.destroy_node()
    with pytest.raises(ValueError, match="'biobots' .* or 'agents'"):
        ControllerNode(context=ctx, phases=SCHEDULE)


def test_schedule_file_parameter_errors_name_the_file(ctx, tmp_path):
    f = tmp_path / "sched.yaml"
    f.write_text("- {name: I, motion: NM, t_start: 0, t_end: 40}\n- {name: II, motion: FLY, t_start: 40, t_end: 50}\n")
    with pytest.raises(ValueError, match=r"sched.yaml: phase 1 \('II'\): unknown motion 'FLY'"):
        ControllerNode(context=ctx, parameter_overrides=[Parameter("agents", value=1),
                                                         Parameter("schedule_file", value=str(f))])
    f.write_text("- {name: I, motion: WF, t_start: 0, t_end: 40}\n")
    ctl = ControllerNode(context=ctx, parameter_overrides=[Parameter("agents", value=1),
                                                           Parameter("schedule_file", value=str(f))])
    assert ctl.phases == (Phase("I", "WF", 0.0, 40.0),)
    ctl.destroy_node()


def test_first_phase_waits_for_min_phase_subscribers(ctx):
    swarm = Swarm(load_arena("d1"), 3, seed=1)
    bots = [BiobotNode(swarm, i, context=ctx) for i in range(swarm.n)]
    h = Harness(ctx, [b.get_name() for b in bots], min_phase_subscribers=2)  # the probe is one reader
    h.add(*bots)
    spin_for(h.ex, 2.0)
    assert h.ctl.switcher.current is None and h.phases == []  # services up, but only 1 of 2 readers
    late = Node("late_reader", context=ctx, enable_rosout=False)
    seen: list[ControllerPhase] = []
    late.create_subscription(ControllerPhase, ROS.phase_topic, seen.append, phase_qos())
    h.add(late)
    assert h.wait_phase(0), "phase A never published once the second reader matched"
    assert spin_until(h.ex, lambda: bool(seen), 5.0) and seen[0].index == 0


def test_a_foreign_clock_is_dropped_and_the_phase_ends_only_when_the_status_confirms(ctx):
    """Issue 22's probe in small: Clock(1e6) from another node must not end the schedule (``clock_hold``)."""
    from swarm_topo_msgs.msg import SwarmStatus
    from swarm_topo_ros.nodes.qos import status_qos

    swarm = Swarm(load_arena("d1"), 3, seed=2)
    bots = [BiobotNode(swarm, i, context=ctx) for i in range(swarm.n)]
    h = Harness(ctx, [b.get_name() for b in bots], clock_hold=True)
    h.add(*bots)
    status_pub = h.probe.create_publisher(SwarmStatus, ROS.status_topic, status_qos())
    assert h.wait_phase(0)
    for _ in range(20):
        h.clock(1e6)
    spin_for(h.ex, 0.3)
    assert h.ctl.switcher.current == 0 and not h.ctl.finished and h.ctl.t_sim == 0.0
    assert h.ctl.sim_clock.dropped[ROS.clock_topic]["beyond the phase end"] >= 1
    h.clock(2.0)  # phase A's end on /clock, not yet on /swarm/status
    spin_for(h.ex, 0.3)
    assert h.ctl.switcher.current == 0
    status_pub.publish(SwarmStatus(stamp=seconds_to_time(2.0)))
    assert h.wait_phase(1), "the confirmed clock did not end phase A"
    assert h.ctl.t_sim == 2.0 and not h.ctl.finished
