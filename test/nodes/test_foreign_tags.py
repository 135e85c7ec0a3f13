"""A foreign writer on /encounter_tags during a run: nothing of it reaches a barcode, all of it is counted.

Emulator + biobots + base station + run monitor in one process (like
``test_graph.py``), once alone and once with an intruder node publishing
valid-looking one-sided tags (stamps around the sim clock, and old ones inside
the current window), far-future stamps, malformed tags and copies of the real
tags it hears.  (A random flood with both directions of pairs forges some
encounters by chance: 13 events in the first window of this run with 2,400
tags on 20 stamps; only counts and SROS2 can catch those, see docs/ros_graph.md.)
"""
from __future__ import annotations

import random
from collections import Counter

import numpy as np
import pytest

rclpy = pytest.importorskip("rclpy")
pytest.importorskip("swarm_topo_msgs.msg")

from rclpy.clock import Clock, ClockType
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from ros_support import make_context, spin_for, spin_until

from swarm_topo_msgs.msg import EncounterTag, SwarmStatus
from swarm_topo_ros.defaults import ROS
from swarm_topo_ros.launch.summary import tag_accounting
from swarm_topo_ros.nodes.base_station import BaseStationNode
from swarm_topo_ros.nodes.convert import barcode_rejections, make_tag, time_to_ns
from swarm_topo_ros.nodes.emulator import EmulatorNode
from swarm_topo_ros.nodes.qos import status_qos, tag_qos
from swarm_topo_ros.nodes.run_monitor import RunMonitorNode
from swarm_topo_ros.protocol import tag_admission as tf
from swarm_topo_ros.protocol.tag_auth import new_key_file

S = 1_000_000_000
STEP = S // 10
AGENTS, DURATION = 100, 30.0


class Intruder(Node):
    """Publishes foreign tags every 5 wall ms until the sim clock nears ``stop_s``; counts what it sent by kind."""

    BURST = 12

    def __init__(self, context, stop_s: float, pairs: tuple[float, float] | None = None) -> None:
        super().__init__("intruder", context=context)
        self.stop_ns = int(stop_s * S)
        #: forge two-sided pairs (issue 22's probe) while the sim clock is in this span (s), nothing else
        self.pairs = None if pairs is None else (int(pairs[0] * S), int(pairs[1] * S))
        self.rng = random.Random(7)
        self.sent: Counter = Counter()
        self.clock_ns: int | None = None
        self._mine: set = set()
        self._pub = self.create_publisher(EncounterTag, ROS.tag_topic, tag_qos())
        self.create_subscription(EncounterTag, ROS.tag_topic, self._copy, tag_qos())
        self.create_subscription(SwarmStatus, ROS.status_topic, self._on_status, status_qos())
        self.create_timer(0.005, self._burst, clock=Clock(clock_type=ClockType.STEADY_TIME))

    @property
    def active(self) -> bool:
        return self.clock_ns is not None and self.clock_ns < self.stop_ns

    def _send(self, kind: str, t_ns: int, i: int, j: int) -> None:
        self._mine.add((t_ns, i, j))
        self._pub.publish(make_tag(t_ns, i, j))
        self.sent[kind] += 1

    def _on_status(self, msg: SwarmStatus) -> None:
        self.clock_ns = max(self.clock_ns or 0, time_to_ns(msg.stamp))

    def _copy(self, msg: EncounterTag) -> None:
        key = (time_to_ns(msg.stamp), msg.observer, msg.observed)
        if self.active and key not in self._mine and self.rng.random() < 0.3:
            self._mine.add(key)
            self._pub.publish(msg)  # a replay, verbatim (its MAC too, with a tag key)
            self.sent["copy of a real tag"] += 1

    def _burst(self) -> None:
        if not self.active:
            return
        r, now = self.rng, self.clock_ns
        if self.pairs is not None:
            for _ in range(5 if self.pairs[0] <= now <= self.pairs[1] else 0):
                i, j = r.sample(range(AGENTS), 2)
                t = now + r.randint(1, 5) * STEP  # inside the admitted lead
                self._send("pair", t, i, j)
                self._send("pair", t, j, i)
            return
        for _ in range(self.BURST):
            # observer < observed: never both directions of one pair, so nothing of its own is corroborated
            # (a two-sided forgery gets in: tag admission's limit, test/protocol/test_tag_admission.py)
            i, j = sorted(r.sample(range(AGENTS), 2))
            kind = r.choice(["near", "near", "old", "far", "self", "unknown"])
            if kind == "near":  # on the step grid, up to 2 s after the clock
                self._send(kind, now + r.randint(1, 20) * STEP, i, j)
            elif kind == "old":  # inside the current window
                self._send(kind, max(STEP, now - r.randint(0, 50) * STEP), i, j)
            elif kind == "far":
                self._send(kind, r.choice([10**9 * S, (2**31 - 1) * S, now + 100 * S]), i, j)
            elif kind == "self":
                self._send(kind, now + STEP, i, i)
            else:
                self._send(kind, now + STEP, i, AGENTS + r.randint(0, 10))


def run(tmp_path, intruder: bool, pairs: tuple[float, float] | None = None, tag_key: bool = False):
    """One short d2 run; returns (barcodes, events, station counts, intruder's sent counts, summary accounting).

    ``tag_key``: the emulator and the base station share a fresh tag key (``swarm-topo run --tag-auth``).
    """
    ctx = make_context(tmp_path / "ros_log")
    ex = EventsExecutor(context=ctx)
    if tag_key:
        tmp_path.mkdir(parents=True, exist_ok=True)
    key = [Parameter("tag_key_file", value=str(new_key_file(tmp_path / "tag.key")))] if tag_key else []
    emu = EmulatorNode(context=ctx, parameter_overrides=[Parameter(k, value=v) for k, v in dict(
        arena="d2", agents=AGENTS, duration=DURATION, seed=3, log_period=1000.0,
        min_tag_subscribers=2 if intruder else 1).items()] + key)
    bs = BaseStationNode(context=ctx, parameter_overrides=key)
    mon = RunMonitorNode(context=ctx)
    bad = Intruder(ctx, DURATION - 1.0, pairs) if intruder else None
    for n in [*emu.all_nodes(), bs, mon] + ([bad] if bad else []):
        ex.add_node(n)
    try:
        assert emu.run(ex, wall_timeout=120.0)
        sent = sum(bad.sent.values()) if bad else 0
        assert spin_until(ex, lambda: bs.tracker.confirmed == emu.t
                          and bs.tags_received == emu.tags_published + sent, timeout=30.0)
        assert bs.wait_idle(60.0)
        assert spin_until(ex, lambda: mon.n_barcodes == len(bs.barcodes), timeout=10.0)
        spin_for(ex, 0.1)
        bars = [(b.window_start, b.window_end, b.n_events_window, tuple(b.betti), b.verdict, b.confidence,
                 tuple((iv.dimension, iv.birth, iv.death) for iv in b.intervals)) for b in bs.barcodes]
        ev = bs.store.events()
        counts = dict(received=bs.tags_received, published=emu.tags_published, admitted=bs.tags_admitted,
                      held=bs.admission.held, excess=bs.admission.excess, rejected=bs.tags_rejected,
                      last_barcode=barcode_rejections(bs.barcodes[-1]), reasons=[list(b.reasons) for b in bs.barcodes])
        return bars, (ev.t, ev.a, ev.b), counts, (dict(bad.sent) if bad else {}), tag_accounting(mon)
    finally:
        for n in [*emu.all_nodes(), bs, mon] + ([bad] if bad else []):
            ex.remove_node(n)
        emu.destroy_node()
        bs.destroy_node()
        mon.destroy_node()
        if bad:
            bad.destroy_node()
        ex.shutdown()
        rclpy.try_shutdown(context=ctx)


def test_an_intruder_changes_no_barcode_and_every_foreign_tag_is_counted_by_reason(tmp_path):
    ref_bars, ref_ev, ref, _, (ref_acc, ref_problems) = run(tmp_path / "alone", intruder=False)
    bars, ev, got, sent, (acc, problems) = run(tmp_path / "intruded", intruder=True)
    assert [b[1] for b in ref_bars] == [10.0, 20.0, 30.0] and ref_bars[-1][2] > 100
    assert ref["admitted"] == ref["published"] == ref["received"] and sum(ref["rejected"].values()) == 0
    assert ref_problems == [] and ref_acc["tags_received_exceeds_published"] is False

    # the map is the same: every barcode, every event
    assert bars == ref_bars
    for a, b in zip(ev, ref_ev):
        np.testing.assert_array_equal(a, b)
    assert got["admitted"] == got["published"] == ref["published"] and got["excess"] == 0

    # every foreign tag is counted once, under its reason
    n_sent = sum(sent.values())
    assert sent["far"] > 0 and sent["copy of a real tag"] > 0 and n_sent > 1000
    rej = got["rejected"]
    assert got["received"] == got["published"] + n_sent
    assert sum(rej.values()) + got["held"] == n_sent
    assert rej[tf.AHEAD] == sent["far"]
    assert rej[tf.SELF_ENCOUNTER] == sent["self"] and rej[tf.UNKNOWN_AGENT] == sent["unknown"]
    assert rej[tf.UNCORROBORATED] > 0 and rej[tf.BEHIND] > 0 and rej[tf.DUPLICATE] > 0
    assert rej[tf.INVALID_STAMP] == rej[tf.NO_STATUS] == 0
    # the counts travel in the barcodes and into the run's summary, with the problem named
    assert got["last_barcode"][tf.AHEAD] > 0 and got["last_barcode"][tf.UNCORROBORATED] > 0
    assert acc["tags_received_exceeds_published"] is True and acc["tags_excess"] == 0
    assert acc["tags_rejected"] == got["last_barcode"]
    assert len(problems) == 1 and "tags_received" in problems[0] and tf.UNCORROBORATED in problems[0]


def test_forged_pairs_leave_each_barcode_as_it_was_or_undetermined_with_the_reason(tmp_path):
    """Issue 22 item 2: two-sided forgeries get past corroboration; the barcodes over them say so."""
    from swarm_topo_ros.topology.significance import REASON_UNACCOUNTED

    ref_bars, *_ = run(tmp_path / "alone", intruder=False)
    bars, _ev, got, sent, (acc, problems) = run(tmp_path / "forged", intruder=True, pairs=(12.0, 14.0))
    assert sent["pair"] >= 10 and got["excess"] > 0 and acc["tags_excess"] == got["excess"]
    assert any("forged two-sided tags" in p for p in problems)
    reasons = got["reasons"]
    assert bars[0] == ref_bars[0]  # the window to 10 s holds no forgery
    assert REASON_UNACCOUNTED in reasons[1]  # the one to 20 s does
    for b, ref, why in zip(bars, ref_bars, reasons):
        assert b == ref or (b[4] == "undetermined" and REASON_UNACCOUNTED in why)


def test_with_a_tag_key_every_forged_tag_is_refused_and_every_barcode_is_the_clean_runs(tmp_path):
    """Issue 22 item 2, authentication on: forged pairs and all the rest refused, replays are duplicates."""
    ref_bars, ref_ev, ref, _, _ = run(tmp_path / "alone", intruder=False)
    bars, ev, got, sent, (acc, _problems) = run(tmp_path / "forged", intruder=True, pairs=(12.0, 14.0),
                                                 tag_key=True)
    assert bars == ref_bars  # signed tags, the same events and barcodes
    for a, b in zip(ev, ref_ev):
        np.testing.assert_array_equal(a, b)
    assert got["excess"] == 0 and acc["tags_excess"] == 0 and got["admitted"] == ref["published"]
    rej, forged = got["rejected"], sent["pair"]
    assert forged >= 10 and rej[tf.UNAUTHENTICATED] == forged
    assert sent["copy of a real tag"] > 0
    assert rej[tf.DUPLICATE] + rej[tf.BEHIND] == sent["copy of a real tag"]  # a replay is the same encounter
    assert rej[tf.UNCORROBORATED] == 0 and got["held"] == 0
