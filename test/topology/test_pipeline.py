"""End-to-end estimates on synthetic streams, few-event cases and JSON."""
import dataclasses
import json

import numpy as np
import pytest

from swarm_topo_ros.defaults import TOPOLOGY
from swarm_topo_ros.events import Events
from swarm_topo_ros.topology.event_graph import build_event_graph
from swarm_topo_ros.topology.mds import classical_mds
from swarm_topo_ros.topology.pipeline import (
    TopologyEstimate,
    combine_estimate,
    estimate,
    estimate_window,
    plan_estimate,
)
from swarm_topo_ros.topology.significance import CONFIDENT, REASON_AMBIGUOUS, UNDETERMINED, Significance
from swarm_topo_ros.topology.synthetic import circle_stream, random_walk_stream

# 96 agents on a circle of radius 200 mm at 10 mm/s, half counter-clockwise (paper Fig. 4),
# events within 25 mm; a 40 s window (the hole needs a window short against the
# 125 s revolution, see docs/topology notes on long windows).
CIRCLE = dict(n_agents=96, radius=200.0, speed=10.0, duration=100.0, threshold=25.0)
PARAMS = dataclasses.replace(TOPOLOGY, window=40.0)


@pytest.mark.parametrize("seed,nu", [(0, 1), (1, 1), (2, 2)])
def test_circle_stream_gives_one_hole(seed, nu):
    ev = circle_stream(**CIRCLE, seed=seed)
    est = estimate(ev, dataclasses.replace(PARAMS, nu=nu), seed=seed)
    assert est.betti == (1, 1)
    assert est.description == "1 component, 1 hole"
    h1 = est.barcode.lengths(1)
    assert h1[0] >= est.threshold > h1[1]
    assert est.window == (pytest.approx(ev.t.max() - 40.0), pytest.approx(ev.t.max()))


@pytest.mark.parametrize("seed,nu", [(0, 1), (3, 2)])
def test_two_circles_give_two_components_two_holes(seed, nu):
    ev = circle_stream(**CIRCLE, centres=((0.0, 0.0), (1000.0, 0.0)), seed=seed)
    est = estimate(ev, dataclasses.replace(PARAMS, nu=nu), seed=seed)
    assert est.betti == (2, 2)
    assert np.isinf(est.barcode.h0[:, 1]).sum() == 2
    assert np.isinf(est.landmark_distances).any()


def test_estimate_uses_full_window_graph_and_subsample():
    ev = random_walk_stream(n_agents=100, box=500.0, duration=60.0, seed=2)
    p = dataclasses.replace(TOPOLOGY, n_events=400, n_landmarks=30, window=30.0)
    est = estimate(ev, p, seed=5)
    win = ev.in_window(*est.window)
    assert est.n_events_window == len(win) > 400
    assert est.n_events_used == 400 and est.n_landmarks == 30
    # landmark distances are full-window-graph distances between the landmark events
    ref = build_event_graph(win).distances(est.landmark_index, targets=est.landmark_index)
    assert np.allclose(est.landmark_distances, ref, equal_nan=False)
    assert est.edges.shape == (30, 30)
    assert {"graph", "maxmin", "witness", "persistence"} <= set(est.timings)
    # the disjoint window before, of the same length, confirms (or not) the result
    assert est.previous_window is not None
    assert est.previous_window[1] == pytest.approx(est.window[0])
    assert est.previous_window[1] - est.previous_window[0] == pytest.approx(est.window[1] - est.window[0])
    assert "confirm" in est.timings
    again = estimate(ev, p, seed=5)
    assert np.array_equal(again.landmark_index, est.landmark_index) and again.betti == est.betti


def test_few_and_no_events():
    est = estimate(Events.empty())
    assert est.betti == (0, 0) and est.n_landmarks == 0
    one = estimate(Events.from_arrays([3.0], [0], [1]))
    assert one.betti == (1, 0) and one.n_landmarks == 1
    # two disjoint pairs of agents: two events, two components
    two = estimate(Events.from_arrays([1.0, 2.0], [0, 2], [1, 3]))
    assert two.betti == (2, 0)
    ev = random_walk_stream(n_agents=30, box=300.0, duration=10.0, seed=0)
    assert 0 < len(ev) < TOPOLOGY.n_landmarks
    est = estimate(ev, dataclasses.replace(TOPOLOGY, window=None))
    assert est.n_landmarks <= len(ev)
    # every component of the event graph is one (late-joining parts may add more), and with so
    # few events the estimate says it does not know
    assert est.betti[0] >= build_event_graph(ev).components()[0]
    assert est.verdict == "undetermined" and "too few events in the window" in est.reasons
    # window before all events
    assert estimate(ev, t_end=-100.0).betti == (0, 0)


def test_json_round_trip():
    ev = circle_stream(**CIRCLE, centres=((0.0, 0.0), (1000.0, 0.0)), seed=0)
    est = estimate(ev, PARAMS)
    text = json.dumps(est.to_dict(), allow_nan=False)
    d = json.loads(text)
    assert d["betti"] == [2, 2] and d["description"] == "2 components, 2 holes"
    assert "inf" in text  # infinite bars and distances are encoded as "inf"
    back = TopologyEstimate.from_dict(d)
    assert back.betti == est.betti
    assert np.array_equal(back.edges, est.edges)
    assert np.array_equal(back.landmark_distances, est.landmark_distances)
    assert np.array_equal(back.barcode.h0, est.barcode.h0)
    assert np.array_equal(back.barcode.h1, est.barcode.h1)
    assert back.window == est.window and back.threshold == est.threshold
    json.dumps(estimate(Events.empty()).to_dict(), allow_nan=False)


def test_mds_recovers_planar_distances_and_splits_components():
    rng = np.random.default_rng(0)
    p = rng.uniform(0, 10, (40, 2))
    d = np.linalg.norm(p[:, None] - p[None], axis=-1)
    x = classical_mds(d)
    dx = np.linalg.norm(x[:, None] - x[None], axis=-1)
    assert np.max(np.abs(dx - d)) < 1e-8
    d2 = d.copy()
    d2[:20, 20:] = d2[20:, :20] = np.inf
    x2 = classical_mds(d2)
    assert np.all(np.isfinite(x2))
    dx2 = np.linalg.norm(x2[:20, None] - x2[None, :20], axis=-1)
    assert np.max(np.abs(dx2 - d[:20, :20])) < 1e-8
    assert x2[:20, 0].max() < x2[20:, 0].min()


def test_plot_writes_png(tmp_path):
    from swarm_topo_ros.topology.plots import plot_estimate, skeleton_scale

    ev = circle_stream(**CIRCLE, seed=0)
    est = estimate(ev, PARAMS)
    b, d = est.barcode.h1[0]
    assert b < skeleton_scale(est) < d
    out = plot_estimate(est, tmp_path / "fig" / "circle.png")
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000


def test_component_filter_drops_small_event_components():
    from swarm_topo_ros.topology.pipeline import component_filter
    big = random_walk_stream(n_agents=60, box=300.0, duration=30.0, seed=1)
    # two agents (ids 1000, 1001) that meet only each other: a tiny separate component
    pair = Events.from_arrays(np.array([3.0, 9.0, 15.0]), np.array([1000] * 3), np.array([1001] * 3))
    ev = Events.concatenate([big, pair])
    g = build_event_graph(ev)
    keep, k = component_filter(g, 0.05)
    assert k == 1 and keep.size == len(ev) - 3
    assert not np.isin(ev.a[keep], [1000]).any()
    keep0, k0 = component_filter(g, 0.0)
    assert keep0.size == len(ev) and k0 >= 2
    est_f = estimate(ev, dataclasses.replace(TOPOLOGY, window=None, min_component_fraction=0.05))
    est_0 = estimate(ev, dataclasses.replace(TOPOLOGY, window=None, min_component_fraction=0.0))
    assert est_f.betti[0] == est_0.betti[0] - (k0 - 1) and est_f.n_components_kept == 1
    assert est_f.n_events_kept == len(ev) - 3


def test_plan_windows_then_combine_is_the_estimate():
    """plan_estimate picks the two windows before either is computed (they may run in parallel, as the base
    station's workers do); computing them in either order and combining gives estimate() exactly."""
    ev = random_walk_stream(n_agents=100, box=500.0, duration=120.0)
    params = dataclasses.replace(TOPOLOGY, window=40.0)
    plan = plan_estimate(ev, params, t_end=110.0, seed=4, t_min=20.0, motion="RW")
    (t0, t1), prev = plan.window, plan.previous
    assert t1 == 110.0 and prev is not None and prev[1] == t0 and prev[1] - prev[0] == pytest.approx(t1 - t0)
    older = estimate_window(ev, params, plan, previous=True)  # the confirming window first
    newer = estimate_window(ev, params, plan)
    got = combine_estimate(plan, newer, older)
    want = estimate(ev, params, t_end=110.0, seed=4, t_min=20.0, motion="RW")
    assert (got.betti, got.verdict, got.confidence, got.reasons) == (want.betti, want.verdict, want.confidence,
                                                                      want.reasons)
    assert got.window == want.window and got.previous_window == want.previous_window
    assert got.previous_window == (prev if newer.verdict == CONFIDENT else None)  # only a confident one is confirmed
    np.testing.assert_array_equal(got.edges, want.edges)

    no_room = plan_estimate(ev, params, t_end=110.0, seed=4, t_min=100.0, motion="RW")
    assert no_room.previous is None
    with pytest.raises(ValueError, match="no confirming window"):
        estimate_window(ev, params, no_room, previous=True)
    off = plan_estimate(ev, dataclasses.replace(params, confirm_previous_window=False), t_end=110.0)
    assert off.previous is None and not off.confirm
    # a growing wall trace confirms only where the boundary rule applies (WF), and only when asked
    grow = dataclasses.replace(params, confirm_boundary_growth=True)
    same = dataclasses.replace(params, confirm_boundary_growth=False)
    two, one = Significance((2, 2), CONFIDENT, 0.9), Significance((1, 1), CONFIDENT, 0.8)
    for motion, p, want in (("WF", grow, CONFIDENT), ("RW", grow, UNDETERMINED), ("WF", same, UNDETERMINED)):
        pl = plan_estimate(ev, p, t_end=110.0, seed=4, t_min=20.0, motion=motion)
        got = combine_estimate(pl, dataclasses.replace(newer, significance=two),
                               dataclasses.replace(older, significance=one))
        assert got.verdict == want and got.betti == newer.betti, (motion, p.confirm_boundary_growth)
    # components merged since the confirming window confirm only in the interior, and only when asked
    merge = dataclasses.replace(params, confirm_merged_components=True)
    plain = dataclasses.replace(params, confirm_merged_components=False)
    mixed, split = Significance((1, 1), CONFIDENT, 0.9), Significance((2, 1), CONFIDENT, 0.8)
    for motion, p, want in (("RW", merge, CONFIDENT), ("NM", merge, CONFIDENT), ("WF", merge, UNDETERMINED),
                            ("RW", plain, UNDETERMINED)):
        pl = plan_estimate(ev, p, t_end=110.0, seed=4, t_min=20.0, motion=motion)
        got = combine_estimate(pl, dataclasses.replace(newer, significance=mixed),
                               dataclasses.replace(older, significance=split))
        assert got.verdict == want and got.betti == newer.betti, (motion, p.confirm_merged_components)


def test_subsamples_vote_on_the_same_window():
    """subsamples = 3: the window's Betti numbers are those the majority of its subsample seeds give
    (seeds s, s + 2, s + 4 of the single-subsample estimate), computed only until the vote is decided."""
    ev = random_walk_stream(n_agents=100, box=500.0, duration=120.0)
    one = dataclasses.replace(TOPOLOGY, window=40.0)
    three = dataclasses.replace(one, subsamples=3)
    plan = plan_estimate(ev, three, t_end=110.0, seed=4, t_min=20.0, motion="RW")
    for previous in (False, True):
        singles = [estimate_window(ev, one, dataclasses.replace(plan, seed=plan.seed + 2 * j), previous)
                   for j in range(3)]
        got = estimate_window(ev, three, plan, previous)
        computed = 2 if singles[0].betti == singles[1].betti else 3
        assert got.subsample_betti == [e.betti for e in singles[:computed]]
        # only subsamples whose one doubt is the ambiguity band vote
        votes = [e.betti for e in singles[:computed] if set(e.reasons) <= {REASON_AMBIGUOUS}]
        if votes:
            majority = max(votes, key=votes.count)
            # the first voting subsample with those Betti numbers carries the bars
            carrier = next(e for e in singles[:computed] if e.betti == majority and set(e.reasons) <= {REASON_AMBIGUOUS})
            assert got.betti == majority and (got.verdict == "confident") == (votes.count(majority) >= 2)
            np.testing.assert_array_equal(got.edges, carrier.edges)
        else:
            assert got.verdict == "undetermined" and got.betti == singles[0].betti
    est = estimate(ev, three, t_end=110.0, seed=4, t_min=20.0, motion="RW")
    assert json.loads(json.dumps(est.to_dict()))["subsample_betti"] == [list(b) for b in est.subsample_betti]
    assert TopologyEstimate.from_dict(est.to_dict()).subsample_betti == est.subsample_betti
    # a clear hole: the first two subsamples agree, so the third is never computed
    ring = estimate(circle_stream(**CIRCLE, seed=0), dataclasses.replace(PARAMS, subsamples=3), seed=0)
    assert ring.betti == (1, 1) and ring.subsample_betti == [(1, 1), (1, 1)]
    assert ring.previous is not None and ring.previous.subsample_betti == [(1, 1), (1, 1)]
    # the default (one subsample) is the estimate of before: no vote, no subsample list
    assert estimate(ev, one, t_end=110.0, seed=4, t_min=20.0, motion="RW").subsample_betti == []


def test_settle_keeps_random_walk_windows_off_the_start_of_their_phase():
    ev = random_walk_stream(n_agents=300, box=800.0, duration=120.0, seed=1)
    settled = dataclasses.replace(TOPOLOGY, settle=45.0)
    off = plan_estimate(ev, TOPOLOGY, t_end=100.0, t_min=20.0, motion="RW")
    on = plan_estimate(ev, settled, t_end=100.0, t_min=20.0, motion="RW")
    assert off.window[0] < 65.0 and off.previous is not None and off.previous[0] >= 20.0
    assert on.window == (65.0, 100.0) and on.previous is None  # no room for a confirming window after 65 s
    nm_on = plan_estimate(ev, settled, t_end=100.0, t_min=20.0, motion="NM")
    nm_off = plan_estimate(ev, TOPOLOGY, t_end=100.0, t_min=20.0, motion="NM")
    assert (nm_on.window, nm_on.previous) == (nm_off.window, nm_off.previous)  # other motions: from the start
    later = plan_estimate(ev, settled, t_end=119.0, t_min=0.0, motion="RW")
    assert later.window[0] >= 45.0 and (later.previous is None or later.previous[0] >= 45.0)
    early = estimate(ev, settled, t_end=50.0, t_min=20.0, motion="RW")  # inside the settling time: no events
    assert early.verdict == UNDETERMINED and early.window == (50.0, 50.0)


@pytest.mark.parametrize("settle", [-1.0, float("nan"), float("inf")])
def test_plan_rejects_a_settling_time_that_is_not_a_duration(settle):
    ev = random_walk_stream(n_agents=100, box=600.0, duration=10.0, seed=0)
    with pytest.raises(ValueError, match="settle"):
        plan_estimate(ev, dataclasses.replace(TOPOLOGY, settle=settle), motion="RW")


def test_an_undetermined_estimate_is_not_confirmed():
    """Only a confident estimate can be confirmed or demoted: an undetermined primary window is final, its
    confirming window is not computed (estimate) and, where it was computed beside it (the base station's
    workers), not used; a confident one carries its confirming window as before."""
    from swarm_topo_ros.topology.pipeline import needs_confirming
    ev = random_walk_stream(n_agents=100, box=500.0, duration=120.0)
    params = dataclasses.replace(TOPOLOGY, window=40.0)
    plan = plan_estimate(ev, params, t_end=110.0, seed=4, t_min=20.0, motion="RW")
    newer, older = estimate_window(ev, params, plan), estimate_window(ev, params, plan, previous=True)
    undecided = Significance(newer.betti, UNDETERMINED, 0.3, [REASON_AMBIGUOUS])
    sure = Significance(newer.betti, CONFIDENT, 0.9, [])
    und_in = dataclasses.replace(newer, significance=undecided, verdict=UNDETERMINED, confidence=0.3,
                                 reasons=[REASON_AMBIGUOUS])
    sure_in = dataclasses.replace(newer, significance=sure)
    assert not needs_confirming(plan, und_in) and needs_confirming(plan, sure_in)
    und = combine_estimate(plan, und_in, older)
    assert (und.verdict, und.confidence, und.reasons) == (UNDETERMINED, 0.3, [REASON_AMBIGUOUS])
    assert und.previous is None and und.previous_betti is None and "confirm" not in und.timings
    conf = combine_estimate(plan, sure_in, older)
    assert conf.previous is older and conf.previous_betti == older.betti
    # estimate() computes the confirming window exactly when it is needed
    for t_end in (60.0, 80.0, 100.0, 110.0):
        est = estimate(ev, params, t_end=t_end, seed=4, t_min=20.0, motion="RW")
        p = plan_estimate(ev, params, t_end=t_end, seed=4, t_min=20.0, motion="RW")
        assert (est.previous is not None) == (p.previous is not None and est.significance is not None
                                              and estimate_window(ev, params, p).verdict == CONFIDENT)


def test_walk_metric_applies_to_the_listed_motions_only():
    from swarm_topo_ros.topology.estimate_plan import plan_estimate

    ev = random_walk_stream(n_agents=60, box=400.0, duration=60.0)
    p = dataclasses.replace(TOPOLOGY, walk_metric_motions=("RW",))
    time_only = dataclasses.replace(TOPOLOGY, walk_metric_motions=())
    assert TOPOLOGY.walk_metric_motions == ("RW",)  # the default since session 24
    assert plan_estimate(ev, p, 60.0, motion="RW").walk_tau == pytest.approx(2.0)  # Table I: 30 mm / 15 mm/s
    assert plan_estimate(ev, p, 60.0, motion="WF").walk_tau == 0.0
    assert plan_estimate(ev, p, 60.0, motion="NM").walk_tau == 0.0
    assert plan_estimate(ev, time_only, 60.0, motion="RW").walk_tau == 0.0
    rw = estimate(ev, p, 60.0, motion="RW")
    assert rw.filtration_end < estimate(ev, time_only, 60.0, motion="RW").filtration_end  # a shorter metric
    with pytest.raises(ValueError, match="walk_tau"):
        plan_estimate(ev, dataclasses.replace(p, walk_tau=0.0), 60.0, motion="RW")


def test_the_reported_threshold_is_the_capped_floor():
    """With ``max_floor`` the estimate's threshold (s) is the floor the rule used: the cap where the
    scale-free floor is larger, as the hole resolution reads it."""
    from swarm_topo_ros.topology.synthetic import random_walk_stream

    ev = random_walk_stream(n_agents=150, box=800.0, duration=60.0)
    free = estimate(ev, dataclasses.replace(TOPOLOGY, max_floor=None), seed=0)
    assert free.threshold > 0.5
    capped = estimate(ev, dataclasses.replace(TOPOLOGY, max_floor=0.5), seed=0)
    assert capped.threshold == 0.5
    assert estimate(ev, dataclasses.replace(TOPOLOGY, max_floor=1e6), seed=0).threshold == free.threshold
