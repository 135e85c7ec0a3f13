"""The emulator's holds (protocol/hold_gate.py)."""
import math

from swarm_topo_ros.protocol.hold_gate import HoldGate, SubscriberGate


def test_controller_hold_waits_for_the_first_phase_then_holds_at_its_end():
    g = HoldGate(math.inf, True, math.inf)
    assert g.blocked(0.0, 0.1) == "waiting for the first /controller/phase"
    g.on_phase(40.0, False, 0.0)
    assert g.blocked(0.0, 0.1) is None and g.blocked(39.9, 0.1) is None
    assert g.blocked(40.0, 0.1) == "held at 40 s"
    g.on_phase(150.0, False, 40.0)
    assert g.blocked(40.0, 0.1) is None


def test_finished_phase_ends_the_run_at_its_t_end():
    g = HoldGate(800.0, True, math.inf)
    g.on_phase(90.0, False, 0.0)
    g.on_phase(90.0, True, 90.0)
    assert g.duration == 90.0 and g.done and g.blocked(90.0, 0.1) == "duration reached"


def test_max_lead_holds_until_a_barcode_releases():
    g = HoldGate(math.inf, False, 15.0)
    assert g.hold_until(0.0) == 15.0 and g.blocked(14.9, 0.1) is None and g.blocked(15.0, 0.1) == "held at 15 s"
    assert not g.on_barcode(math.inf)
    assert g.on_barcode(10.0) and g.hold_until(15.0) == 25.0


def test_recorder_hold_keeps_the_swarm_within_max_lead_of_the_bag():
    g = HoldGate(math.inf, False, 15.0, recorder_hold=True, recorder_backlog=100)
    g.on_barcode(100.0)  # the base station is far ahead: only the recorder holds
    assert g.hold_until(0.0) == 15.0 and g.blocked(15.0, 0.1) == "held at 15 s"
    g.on_recorder(12.0, 50)
    assert g.hold_until(15.0) == 27.0 and g.blocked(15.0, 0.1, tags_published=150) is None
    g.on_recorder(5.0, 40)  # progress never goes back
    assert g.recorded_through == 12.0 and g.tags_recorded == 50


def test_recorder_hold_bounds_the_tags_not_yet_in_the_bag():
    g = HoldGate(math.inf, False, math.inf, recorder_hold=True, recorder_backlog=100)
    assert g.blocked(3.0, 0.1, tags_published=100) is None
    assert g.blocked(3.0, 0.1, tags_published=101) == "held: the recorder is more than 100 tags behind"
    g.on_recorder(2.0, 1)
    assert g.blocked(3.0, 0.1, tags_published=101) is None


def test_recorder_behind_says_what_the_bag_lacks_at_the_end():
    g = HoldGate(10.0, False, math.inf, recorder_hold=True)
    g.on_recorder(9.9, 500)
    assert g.recorder_behind(10.0, 520) == "the recorder holds 500 of 520 tags, every tag only through 9.9 s"
    g.on_recorder(10.0, 520)
    assert g.recorder_behind(10.0, 520) is None
    # without the hold nothing is asked of the recorder
    free = HoldGate(10.0, False, math.inf)
    assert free.recorder_behind(10.0, 520) is None and free.blocked(0.0, 0.1, tags_published=10**9) is None


def test_duration_is_reached_after_the_step_that_gets_there():
    g = HoldGate(1.0, False, math.inf)
    g.after_step(0.9)
    assert not g.done
    g.after_step(1.0000000001)
    assert g.done
    assert HoldGate(0.0, False, math.inf).done


def test_subscriber_gate_settles_once_every_reader_matched():
    gate = SubscriberGate(2, 1, 1.0)
    tags, status = [1], [1]
    assert gate.check(0.0, lambda: tags[0], lambda: status[0]) == "waiting for 2 tag subscribers (have 1)"
    tags[0] = 2
    assert gate.check(1.0, lambda: tags[0], lambda: status[0]).startswith("tag subscribers matched; settling")
    status[0] = 0  # a reader lost while settling: start over
    assert gate.check(1.5, lambda: tags[0], lambda: status[0]) == "waiting for 1 status subscribers (have 0)"
    status[0] = 1
    assert gate.check(2.0, lambda: tags[0], lambda: status[0]) is not None
    assert gate.check(3.0, lambda: tags[0], lambda: status[0]) is None
    assert gate.ok and (gate.matched_at, gate.settled_at) == (2.0, 3.0)
    assert gate.check(4.0, lambda: 0, lambda: 0) is None  # passed for good
    assert SubscriberGate(0, 0, 1.0).ok
