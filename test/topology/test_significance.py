"""The significance rule: gap cut with a floor, ambiguity band, verdict, confidence, confirmation."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from swarm_topo_ros.defaults import TOPOLOGY
from swarm_topo_ros.topology.significance import (
    CONFIDENT,
    REASON_AMBIGUOUS,
    REASON_FEW_EVENTS,
    REASON_NO_SECOND,
    REASON_OPEN_BOUNDARY,
    REASON_SOCIAL,
    REASON_SPLIT_VOTE,
    REASON_UNCONFIRMED,
    UNDETERMINED,
    ComponentBars,
    Significance,
    confirm,
    floor_fraction,
    gap_cut,
    grown_trace,
    judge,
    quorum,
    vote,
    vote_decided,
)

P = dataclasses.replace(TOPOLOGY, min_persistence_fraction=0.14, feature_gap=1.5, ambiguity_band=1.1, max_floor=None)


def comp(h1, h0=(), scale=1.0):
    return ComponentBars(np.asarray(h1, dtype=float), np.asarray(h0, dtype=float), scale)


def test_gap_cut_counts_every_bar_above_the_gap():
    # two similar pillars: both bars count (the old rule could add one at most)
    assert gap_cut(np.array([0.30, 0.26, 0.08, 0.07]), 0.14, 1.5, 1.1)[0] == 2
    # three holes above one gap
    assert gap_cut(np.array([0.137, 0.127, 0.121, 0.037, 0.03]), 0.12, 1.5, 1.1)[0] == 3
    # a bar under the floor is never a feature, whatever the gap
    assert gap_cut(np.array([0.10, 0.02]), 0.14, 1.5, 1.1)[0] == 0
    # no gap: a continuum of noise
    assert gap_cut(np.array([0.16, 0.15, 0.14, 0.13]), 0.14, 1.5, 1.1)[0] == 0
    assert gap_cut(np.zeros(0), 0.14, 1.5, 1.1) == (0, math.inf)
    # the lowest qualifying gap wins: 0.4 | 0.25, 0.2 | 0.05 gives three features
    assert gap_cut(np.array([0.4, 0.25, 0.2, 0.05]), 0.14, 1.5, 1.1)[0] == 3


def test_margin_is_negative_inside_the_band_and_positive_outside():
    k, m = gap_cut(np.array([0.30, 0.05]), 0.14, 1.5, 1.1)  # ratio 6, far above the floor
    assert k == 1 and m > 1
    k, m = gap_cut(np.array([0.30, 0.19]), 0.14, 1.5, 1.1)  # nothing below 0.19: both are features
    assert k == 2 and m > 0
    k, m = gap_cut(np.array([0.30, 0.19, 0.13]), 0.14, 1.5, 1.1)  # gap 1.58 passes by < 1.1x
    assert k == 1 and m < 0
    k, m = gap_cut(np.array([0.135, 0.02]), 0.14, 1.5, 1.1)  # just under the floor: ambiguous
    assert k == 0 and m < 0
    k, m = gap_cut(np.array([0.06, 0.05]), 0.14, 1.5, 1.1)  # far under the floor: clear noise
    assert k == 0 and m > 0


def test_judge_scale_free_per_component_with_finite_h0():
    # the same fractions at any scale give the same answer
    for scale in (1.0, 37.0, 1e4):
        sig = judge([comp(np.array([0.3, 0.04]) * scale, scale=scale)], 3000, 200, P)
        assert sig.betti == (1, 1) and sig.verdict == CONFIDENT and 0.5 <= sig.confidence <= 1.0
    # two components each with its own hole; a late-joining part is a finite H0 feature
    sig = judge([comp([0.4, 0.03]), comp([0.3, 0.02], h0=[0.5, 0.01])], 3000, 200, P)
    assert sig.betti == (3, 2)


def test_judge_undetermined_with_reasons():
    amb = judge([comp([0.30, 0.19, 0.13])], 3000, 200, P)
    assert amb.verdict == UNDETERMINED and REASON_AMBIGUOUS in amb.reasons and amb.confidence < 0.5
    few = judge([comp([0.3, 0.02])], 150, 100, P)  # under min_events
    assert few.verdict == UNDETERMINED and REASON_FEW_EVENTS in few.reasons
    assert few.confidence <= P.low_data_confidence
    assert judge([], 0, 0, P).verdict == UNDETERMINED


def test_confirm_needs_the_same_betti_in_the_previous_window():
    a = Significance((1, 2), CONFIDENT, 0.9)
    assert confirm(a, Significance((1, 2), CONFIDENT, 0.7)).verdict == CONFIDENT
    assert confirm(a, Significance((1, 2), CONFIDENT, 0.7)).confidence == pytest.approx(0.7)
    other = confirm(a, Significance((1, 1), CONFIDENT, 0.9))
    assert other.verdict == UNDETERMINED and REASON_UNCONFIRMED in other.reasons and other.betti == (1, 2)
    none = confirm(a, None)
    assert none.verdict == UNDETERMINED and REASON_NO_SECOND in none.reasons
    unsure = confirm(a, Significance((1, 2), UNDETERMINED, 0.3, [REASON_AMBIGUOUS]))
    assert unsure.verdict == UNDETERMINED and REASON_AMBIGUOUS in unsure.reasons


def test_significance_to_dict_is_json_native():
    d = judge([comp([0.3, 0.02])], 3000, 200, P).to_dict()
    assert d["verdict"] == CONFIDENT and isinstance(d["confidence"], float) and d["betti"] == [1, 1]


def _sub(betti, *reasons):
    """One subsample's judgment: confident without reasons, else undetermined with them."""
    return Significance(betti, UNDETERMINED if reasons else CONFIDENT, 0.3 if reasons else 0.8, list(reasons))


def test_vote_takes_the_majority_of_voting_subsamples():
    amb = REASON_AMBIGUOUS
    i, sig = vote([_sub((1, 2), amb), _sub((1, 1)), _sub((1, 2))], 3)
    # two of three say (1, 2), one of them inside the band: the band alone does not stop a vote
    assert (i, sig.betti, sig.verdict, sig.reasons) == (0, (1, 2), CONFIDENT, [])
    assert sig.confidence == pytest.approx(2 / 3)
    assert vote([_sub((1, 1))] * 3, 3)[1].confidence == pytest.approx(1.0)
    # no majority: undetermined, the most-voted Betti numbers, and why
    i, sig = vote([_sub((1, 1)), _sub((1, 2)), _sub((1, 3))], 3)
    assert (sig.betti, sig.verdict, sig.reasons) == ((1, 1), UNDETERMINED, [REASON_SPLIT_VOTE])
    assert sig.confidence < 0.5
    # a subsample with any other doubt does not vote, and its reason is kept
    i, sig = vote([_sub((2, 1), REASON_SOCIAL), _sub((1, 1)), _sub((2, 1), REASON_SOCIAL)], 3)
    assert (i, sig.betti, sig.verdict) == (1, (1, 1), UNDETERMINED)
    assert sig.reasons == [REASON_SOCIAL, REASON_SPLIT_VOTE]
    # a quorum other than the majority
    assert vote([_sub((1, 1)), _sub((1, 1)), _sub((1, 0))], 3, need=3)[1].verdict == UNDETERMINED
    assert vote([_sub((1, 1)), _sub((1, 0), amb)], 2, need=1)[1].betti == (1, 1)


def test_one_subsample_is_its_own_vote():
    sig = _sub((1, 1), REASON_AMBIGUOUS)
    assert vote([sig], 1) == (0, sig)


def test_vote_decided_stops_when_the_rest_cannot_change_it():
    one, two = _sub((1, 1)), _sub((1, 2))
    assert not vote_decided([one], 3)
    assert vote_decided([one, one], 3)  # a majority of 3 already
    assert not vote_decided([one, two], 3)  # the third decides
    assert vote_decided([_sub((1, 1), REASON_SOCIAL)] * 2, 3)  # no majority can form any more
    assert not vote_decided([one, one], 3, need=3) and vote_decided([one, one, two], 3, need=3)


@pytest.mark.parametrize("k,need", [(0, None), (3, 0), (3, 4)])
def test_quorum_refuses_impossible_settings(k, need):
    with pytest.raises(ValueError, match="subsample"):
        quorum(k, need)


def test_a_growing_wall_trace_confirms_under_wall_following():
    one_ring, two_rings = Significance((1, 1), CONFIDENT, 0.8), Significance((2, 2), CONFIDENT, 0.9)
    # the inner ring closed only in the later window: the same Betti numbers are asked without growth
    assert REASON_UNCONFIRMED in confirm(two_rings, one_ring).reasons
    grown = confirm(two_rings, one_ring, growth=True)
    assert (grown.verdict, grown.betti, grown.confidence) == (CONFIDENT, (2, 2), pytest.approx(0.8))
    # such an estimate is a growing trace, a lower bound; the same Betti numbers twice is a count, and an
    # undetermined or unconfirmed estimate is neither
    assert grown_trace(grown.betti, (1, 1), grown.verdict)
    assert not grown_trace((2, 2), (2, 2), CONFIDENT) and not grown_trace((2, 2), [2, 2], CONFIDENT)
    assert not grown_trace((2, 2), (1, 1), UNDETERMINED) and not grown_trace((2, 2), None, CONFIDENT)
    plain = confirm(two_rings, one_ring)
    assert not grown_trace(plain.betti, (1, 1), plain.verdict)
    # a ring that went away, or an earlier window that was not itself clear, does not confirm
    assert REASON_UNCONFIRMED in confirm(one_ring, two_rings, growth=True).reasons
    open_arc = Significance((1, 0), UNDETERMINED, 0.3, [REASON_OPEN_BOUNDARY])
    assert confirm(one_ring, open_arc, growth=True).verdict == UNDETERMINED
    more_parts = Significance((2, 1), CONFIDENT, 0.8)
    assert REASON_UNCONFIRMED in confirm(Significance((1, 2), CONFIDENT, 0.8), more_parts, growth=True).reasons


def test_interior_components_that_merged_since_the_previous_window_confirm():
    one_hole = Significance((1, 1), CONFIDENT, 0.8)
    split = Significance((2, 1), UNDETERMINED, 0.45, [REASON_SOCIAL])  # sub-swarms not yet mixed
    assert REASON_UNCONFIRMED in confirm(one_hole, split).reasons  # the same Betti numbers asked by default
    mixed = confirm(one_hole, split, merged=True)
    assert (mixed.verdict, mixed.betti, mixed.reasons) == (CONFIDENT, (1, 1), [])
    assert mixed.confidence == pytest.approx(0.45)  # the smaller of the two, as always
    # the loops must recur; more components now than before (a split that appeared) does not confirm;
    # any other doubt of the previous window still counts
    assert REASON_UNCONFIRMED in confirm(one_hole, Significance((2, 0), CONFIDENT, 0.8), merged=True).reasons
    assert REASON_UNCONFIRMED in confirm(Significance((2, 1), CONFIDENT, 0.8), one_hole, merged=True).reasons
    noisy = Significance((2, 1), UNDETERMINED, 0.3, [REASON_AMBIGUOUS, REASON_SOCIAL])
    assert confirm(one_hole, noisy, merged=True).reasons == [REASON_AMBIGUOUS]
    # the same Betti numbers with a sub-swarm doubt still carry it: that split is the primary's too
    assert confirm(split, split, merged=True).reasons == [REASON_SOCIAL]


def test_a_floor_in_absolute_time_caps_the_scale_free_one():
    """``max_floor`` (s): a large room's floor (a fraction of its filtration end) is at most that many seconds,
    so a hole's 8 s bar in a 100 s room counts as it would in a small room; a small room keeps its own floor."""
    # the default: the threshold up to which the resolution datasheet measured its 200 mm, one number
    assert TOPOLOGY.max_floor == TOPOLOGY.resolution_reference_threshold == 3.556
    capped = dataclasses.replace(P, max_floor=3.5)
    assert floor_fraction(100.0, P) == 0.14 and floor_fraction(100.0, capped) == pytest.approx(0.035)
    assert floor_fraction(20.0, capped) == 0.14  # 0.14 x 20 s = 2.8 s is under the cap
    big = comp([8.0, 1.0, 0.9], scale=100.0)
    assert judge([big], 3000, 200, P).betti == (1, 0)
    sig = judge([big], 3000, 200, capped)
    assert sig.betti == (1, 1) and sig.verdict == CONFIDENT
    small = comp([2.0, 0.5], scale=20.0)  # 0.1 of its scale: under the floor either way
    assert judge([small], 3000, 200, P).betti == judge([small], 3000, 200, capped).betti == (1, 0)


def test_the_floor_cap_leaves_wall_traces_alone():
    """A wall-following estimate keeps the scale-free floor: the cap's meaning (the resolution datasheet) is
    the interior's."""
    capped = dataclasses.replace(P, max_floor=3.5)
    assert floor_fraction(100.0, capped, boundary=True) == 0.14
    trace = comp([8.0, 1.0], scale=100.0)  # a loop under the scale-free floor, over the cap
    assert judge([trace], 3000, 200, capped).betti == (1, 1)  # the interior counts it
    assert judge([trace], 3000, 200, capped, boundary=True).betti == (1, 0)  # a wall trace does not
