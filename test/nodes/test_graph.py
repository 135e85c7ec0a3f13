"""Emulator + biobots + base station in one process: lossless tags, holds, barcodes, bad tags."""
from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("rclpy")
pytest.importorskip("swarm_topo_msgs.msg")

from builtin_interfaces.msg import Time
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from ros_support import make_context, run_graph, spin_for, spin_until

from swarm_topo_msgs.msg import Barcode, ControllerPhase, EncounterTag, SwarmStatus
from swarm_topo_ros.defaults import ROS, TOPOLOGY
from swarm_topo_ros.nodes.base_station import BaseStationNode
from swarm_topo_ros.nodes.convert import barcode_to_dict
from swarm_topo_ros.nodes.emulator import EmulatorNode
from swarm_topo_ros.nodes.qos import barcode_qos, phase_qos, status_qos, tag_qos
from swarm_topo_ros.sim.arena import load_arena
from swarm_topo_ros.sim.run import simulate
from swarm_topo_ros.topology.pipeline import estimate


def emulator(ctx, **params) -> EmulatorNode:
    params.setdefault("log_period", 1000.0)
    return EmulatorNode(context=ctx, parameter_overrides=[Parameter(k, value=v) for k, v in params.items()])


def test_every_tag_reaches_the_base_station(ros_context, executor):
    emu, bs = run_graph(ros_context, executor, arena="d1", agents=40, duration=30.0, seed=5)
    per_bot = sum(b.tags_published for b in emu.biobots)
    assert emu.tags_published == per_bot > 100
    assert bs.tags_received == emu.tags_published and bs.tags_dropped == 0
    # the events the base station holds are exactly the simulator's, offline, same seed
    ref = simulate(load_arena("d1"), 40, 30.0, "NM", seed=5).events.canonical()
    got = bs.store.events()
    assert len(got) == len(ref) == emu.tags_published // 2
    np.testing.assert_allclose(got.t, ref.t, atol=1e-9)
    np.testing.assert_array_equal(got.a, ref.a)
    np.testing.assert_array_equal(got.b, ref.b)
    # one periodic barcode per barcode_period, each for a lossless window
    assert [b.window_end for b in bs.barcodes] == [10.0, 20.0, 30.0]
    assert all(b.tags_received >= 0 and not b.phase_end for b in bs.barcodes)
    emu.destroy_node()
    bs.destroy_node()


def test_controller_hold_and_max_lead(ros_context, executor):
    emu = emulator(ros_context, arena="d1", agents=10, duration=12.0, controller_hold=True, max_lead=7.0)
    ctl = Node("fake_controller", context=ros_context)
    phase_pub = ctl.create_publisher(ControllerPhase, ROS.phase_topic, phase_qos())
    bar_pub = ctl.create_publisher(Barcode, ROS.barcode_topic, barcode_qos())
    for n in [*emu.all_nodes(), ctl]:
        executor.add_node(n)
    emu.start(executor)
    spin_for(executor, 0.3)
    assert emu.steps == 0, "controller_hold: no step before the first phase"
    phase_pub.publish(ControllerPhase(index=0, name="I", motion="NM", tau_exit=7.69, t_start=0.0, t_end=2.5))
    assert spin_until(executor, lambda: emu.t >= 2.5, timeout=10.0)
    spin_for(executor, 0.3)
    assert emu.t == 2.5, "never past the phase's t_end"
    phase_pub.publish(ControllerPhase(index=1, name="II", motion="WF", tau_exit=math.inf, t_start=2.5,
                                      t_end=math.inf))
    assert spin_until(executor, lambda: emu.t >= 7.0, timeout=10.0)
    spin_for(executor, 0.3)
    assert emu.t == 7.0, "max_lead: never more than 7 s ahead of the newest barcode (none yet: t0 = 0)"
    bar_pub.publish(Barcode(window_end=4.0))
    assert spin_until(executor, lambda: emu.t >= 11.0, timeout=10.0)
    spin_for(executor, 0.3)
    assert emu.t == 11.0
    phase_pub.publish(ControllerPhase(index=1, name="II", finished=True, t_start=2.5, t_end=math.inf))
    bar_pub.publish(Barcode(window_end=10.0))
    assert spin_until(executor, lambda: emu.done, timeout=10.0)
    assert emu.t == 12.0
    emu.destroy_node()
    ctl.destroy_node()


@pytest.fixture(scope="module")
def case2(tmp_path_factory):
    """Case 2 of the paper (d2, NM, 150 agents) through the graph, 200 s of sim time."""
    ctx = make_context(tmp_path_factory.mktemp("ros_log"))
    ex = EventsExecutor(context=ctx)
    emu, bs = run_graph(ctx, ex, arena="d2", agents=150, duration=200.0, seed=0)
    yield ctx, ex, emu, bs
    emu.destroy_node()
    bs.destroy_node()
    ex.shutdown()
    import rclpy
    rclpy.try_shutdown(context=ctx)


def test_case2_barcodes_are_the_offline_pipeline(case2):
    """The node is a thin shell: each barcode is estimate() on the simulator's events for its window."""
    _, _, emu, bs = case2
    assert bs.tags_received == emu.tags_published
    ref = simulate(load_arena("d2"), 150, 200.0, "NM", seed=0).events
    periodic = [b for b in bs.barcodes if not b.phase_end]
    assert [b.window_end for b in periodic] == [10.0 * k for k in range(1, 21)]
    for b in periodic[-3:]:
        est = estimate(ref, TOPOLOGY, t_end=b.window_end, seed=0)
        assert list(b.betti) == list(est.betti)
        assert b.n_events_window == est.n_events_window
        # the window is chosen from the events inside the longest one, the same as offline
        assert b.window_start == pytest.approx(est.window[0])
        assert b.window_start >= b.window_end - TOPOLOGY.window - 1e-9
        assert b.verdict == est.verdict and b.confidence == pytest.approx(est.confidence)
        assert list(b.reasons) == list(est.reasons)
        d = barcode_to_dict(b)
        assert len(d["barcode"]["h0"]) == len(est.barcode.h0) and len(d["barcode"]["h1"]) == len(est.barcode.h1)


def test_case2_betti_is_the_truth(case2):
    """d2 under natural motion: one component, one hole (paper case 2, arena truth (1, 1))."""
    _, _, emu, bs = case2
    assert load_arena("d2").truth_interior() == (1, 1)
    last = [b for b in bs.barcodes if not b.phase_end][-1]
    assert last.window_end == 200.0
    assert list(last.betti) == [1, 1], f"betti over time: {[(b.window_end, list(b.betti)) for b in bs.barcodes]}"


def test_late_subscriber_gets_the_last_barcodes(case2):
    ctx, ex, _, bs = case2
    late = Node("late_listener", context=ctx)
    got: list[Barcode] = []
    late.create_subscription(Barcode, ROS.barcode_topic, got.append, barcode_qos())
    ex.add_node(late)
    assert spin_until(ex, lambda: len(got) >= min(50, len(bs.barcodes)), timeout=10.0)
    assert got[-1].window_end == bs.barcodes[-1].window_end == 200.0
    assert list(got[-1].betti) == list(bs.barcodes[-1].betti)
    ex.remove_node(late)
    late.destroy_node()


def test_malformed_tags_are_counted_and_dropped_and_barcodes_wait_for_all_tags(ros_context, executor):
    bs = BaseStationNode(context=ros_context, parameter_overrides=[Parameter("barcode_period", value=1.0)])
    src = Node("rogue", context=ros_context)
    tags = src.create_publisher(EncounterTag, ROS.tag_topic, tag_qos())
    status = src.create_publisher(SwarmStatus, ROS.status_topic, status_qos())
    for n in (bs, src):
        executor.add_node(n)
    assert spin_until(executor, lambda: tags.get_subscription_count() >= 1 and status.get_subscription_count() >= 1)
    status.publish(SwarmStatus(stamp=Time(sec=0), tags_published=0, n_agents=5, hold_until=math.inf))
    assert spin_until(executor, lambda: bs.n_agents == 5)
    bad = [EncounterTag(stamp=Time(sec=0, nanosec=500_000_000), observer=2, observed=2),
           EncounterTag(stamp=Time(sec=0, nanosec=500_000_000), observer=1, observed=7),
           EncounterTag(stamp=Time(sec=0, nanosec=500_000_000), observer=4_000_000_000, observed=1),
           EncounterTag(stamp=Time(sec=0, nanosec=2_000_000_000), observer=1, observed=2)]
    good = [EncounterTag(stamp=Time(sec=0, nanosec=300_000_000), observer=i, observed=j)
            for i, j in [(0, 1), (1, 0), (2, 3), (3, 2)]]
    for m in bad + good[:3]:
        tags.publish(m)
    status.publish(SwarmStatus(stamp=Time(sec=1), tags_published=4, n_agents=5, hold_until=math.inf))
    assert spin_until(executor, lambda: bs.tags_received == 7)
    spin_for(executor, 0.3)
    assert bs.tags_dropped == 4
    assert len(bs.barcodes) == 0, "3 of the 4 announced tags: the window ending at 1 s is not lossless yet"
    tags.publish(good[3])
    assert spin_until(executor, lambda: bs.tracker.confirmed == 1.0)
    assert bs.wait_idle(10.0)
    (b,) = bs.barcodes
    assert b.window_end == 1.0 and b.n_events_window == 2 and b.tags_dropped == 4 and b.tags_received == 8
    assert bs.store.n_duplicates == 2
    bs.destroy_node()
    src.destroy_node()
