"""The adaptive controller's decisions (protocol/adaptive_loop.py)."""
import pytest

from swarm_topo_ros.control.adaptive import AdaptiveParams
from swarm_topo_ros.protocol.adaptive_loop import EXTEND, FINISH, SWITCH, AdaptiveLoop

#: a phase ends once 2 barcodes agree and at least 20 s passed; rates always steady
FAST = AdaptiveParams(min_phase=20.0, min_phase_wf=20.0, min_phase_rw=20.0, stable_updates=2,
                      require_confident=False, require_confident_map=False, max_duration=500.0)


def test_extend_until_stable_then_switch_to_the_next_motion():
    loop = AdaptiveLoop(FAST, 10.0)
    assert (loop.phase.name, loop.phase.t_start, loop.phase.t_end) == ("1", 0.0, 10.0)
    d = loop.decide(10.0, (1, 0), 100, 10.0, "confident")
    assert d.kind == EXTEND and d.phase.t_end == 20.0 and loop.awaiting == 20.0
    d = loop.decide(20.0, (1, 0), 100, 10.0, "confident")
    assert d.kind == SWITCH and d.index == 1
    assert (d.phase.name, d.phase.motion, d.phase.t_start, d.phase.t_end) == ("2", FAST.sequence[1], 20.0, 30.0)
    assert d.ended.t_end == 20.0 and d.ended.betti == (1, 0) and d.ended.n_events == 100
    assert loop.records == [d.ended]


def test_each_ended_phase_counts_its_periodic_barcodes_and_those_that_split_the_free_space():
    loop = AdaptiveLoop(FAST, 10.0)
    for t, b in ((10.0, (2, 0)), (20.0, (1, 0)), (30.0, (1, 0))):
        d = loop.decide(t, b, 100, 10.0, "confident")
    assert d.kind == SWITCH and (d.ended.n_periodic, d.ended.n_split) == (3, 1)
    for t, b in ((40.0, (2, 2)), (50.0, (2, 2))):
        d = loop.decide(t, b, 100, 10.0, "confident")
    assert d.kind == SWITCH and (d.ended.n_periodic, d.ended.n_split) == (2, 2)
    assert [r.to_dict()["n_split"] for r in loop.records] == [1, 2]


def test_a_complex_in_pieces_splits_the_free_space_whatever_its_beta_0():
    """``join_met_pieces`` gives beta_0 = 1 to a complex in two pieces whose agents met: still a split."""
    loop = AdaptiveLoop(FAST, 10.0)
    for t, b, pieces in ((10.0, (1, 0), 2), (20.0, (1, 0), 1)):
        d = loop.decide(t, b, 100, 10.0, "confident", pieces=pieces)
    assert d.kind == SWITCH and (d.ended.n_periodic, d.ended.n_split) == (2, 1)


def test_max_duration_finishes_and_no_decision_after():
    loop = AdaptiveLoop(FAST, 10.0)
    t, d = 0.0, None
    while not loop.finished:
        t += 10.0
        d = loop.decide(t, (1, 0), 100, 10.0, "undetermined")
    assert d.kind == FINISH and d.phase.t_end == t and t <= FAST.max_duration
    assert loop.awaiting is None
    with pytest.raises(RuntimeError):
        loop.decide(t + 10.0, (1, 0), 100, 10.0, "confident")


def test_bad_sequence_or_period_is_refused():
    with pytest.raises(ValueError):
        AdaptiveLoop(AdaptiveParams(sequence=("NM", "XX")), 10.0)
    with pytest.raises(ValueError):
        AdaptiveLoop(FAST, 0.0)
