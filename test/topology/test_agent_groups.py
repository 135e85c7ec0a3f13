"""Agent groups (topology/agent_groups.py) and the interior component rule (significance.check_components)."""
from __future__ import annotations

import dataclasses
import functools

import numpy as np

from swarm_topo_ros.defaults import TOPOLOGY
from swarm_topo_ros.events import Events
from swarm_topo_ros.topology.agent_groups import agent_groups
from swarm_topo_ros.topology.significance import REASON_PIECES_NO_LOOP, REASON_SOCIAL, Significance, check_components


def ev(rows) -> Events:
    t, a, b = np.asarray(rows, dtype=np.float64).T
    return Events.from_arrays(t, a.astype(np.int64), b.astype(np.int64))


def cliques_that_met() -> Events:
    """Two cliques of 12 agents meeting only inside from 20 to 60 s; agents 0 and 12 met once, at t = 1 s."""
    rng = np.random.default_rng(0)
    rows = [(1.0, 0, 12)]
    for t in np.arange(20.0, 60.0, 0.1):
        a, b = rng.choice(12, 2, replace=False) + 12 * int(rng.integers(2))
        rows.append((round(float(t), 1), int(a), int(b)))
    return ev(rows)


@functools.lru_cache(maxsize=1)
def two_rooms_events() -> Events:
    """60 s of RW in two separate rooms from a uniform start (240 agents, seed 1): two physical components."""
    from shapely.geometry import MultiPolygon, box

    from swarm_topo_ros.defaults import INIT
    from swarm_topo_ros.sim.arena import make_arena
    from swarm_topo_ros.sim.run import simulate

    two = make_arena(MultiPolygon([box(-500, -250, -50, 250), box(50, -250, 500, 250)]), "two-rooms", "test")
    return simulate(two, 240, 60.0, "RW", seed=1, init=dataclasses.replace(INIT, mode="uniform")).events


def test_groups_join_through_any_encounter_of_the_span():
    # agents 0-2 and 3-5 meet only among themselves in the window [10, 20]; agent 2 met agent 3 at t = 5
    rows = [(11, 0, 1), (12, 1, 2), (13, 0, 2), (14, 3, 4), (15, 4, 5), (16, 3, 5)]
    assert agent_groups(ev(rows + [(5, 2, 3)]), (10, 20), (10, 20), 0.05) == 2  # the span misses t = 5
    assert agent_groups(ev(rows + [(5, 2, 3)]), (0, 20), (10, 20), 0.05) == 1
    # a pair holding under the fraction of the window's events does not count as a group
    many = rows * 10 + [(17, 8, 9)]
    assert agent_groups(ev(many), (10, 20), (10, 20), 0.05) == 2
    assert agent_groups(ev(rows), (0, 5), (0, 5), 0.05) == 0


def test_more_components_than_groups_is_undetermined_and_says_why():
    sig = Significance((2, 0), "confident", 0.8)
    out = check_components(sig, 1)
    assert out.verdict == "undetermined" and out.reasons == [REASON_SOCIAL] and out.confidence == 0.49
    assert out.betti == (2, 0)
    assert check_components(sig, 2) is sig and check_components(Significance((1, 1), "confident", 0.9), 0).verdict == "confident"


def test_pieces_of_agents_that_met_are_one_component_with_their_loops():
    sig = Significance((2, 1), "confident", 0.8)
    joined = check_components(sig, 1, pieces=2)
    assert joined.betti == (1, 1) and joined.verdict == "confident" and joined.confidence == 0.8 and not joined.reasons
    doubt = check_components(Significance((2, 1), "undetermined", 0.3, ["x"]), 1, pieces=2)
    assert doubt.betti == (1, 1) and doubt.verdict == "undetermined" and doubt.reasons == ["x"]
    assert check_components(Significance((3, 1), "confident", 0.8), 2, pieces=3).betti == (2, 1)
    # pieces are a lower bound on the holes: with no loop in any piece they deny none
    bare = check_components(Significance((2, 0), "confident", 0.8), 1, pieces=2)
    assert bare.betti == (1, 0) and bare.verdict == "undetermined" and bare.reasons == [REASON_PIECES_NO_LOOP]
    # a finite H0 feature (beta_0 above the pieces) or no pieces given: the sub-swarm rule as before
    for out in (check_components(Significance((3, 0), "confident", 0.8), 1, pieces=2), check_components(sig, 1)):
        assert out.verdict == "undetermined" and REASON_SOCIAL in out.reasons and out.betti[0] > 1
    assert check_components(sig, 2, pieces=2) is sig


def test_the_pipeline_names_a_social_split_and_keeps_a_physical_one():
    """A single room from a clustered start, where the estimate splits the swarm (seed 306 of the
    held-out runs of docs/accuracy.md), against two separate rooms from a uniform start."""
    from shapely.geometry import Point, box

    from swarm_topo_ros.sim.arena import make_arena
    from swarm_topo_ros.sim.run import simulate
    from swarm_topo_ros.topology.pipeline import estimate

    room = make_arena(box(-500, -500, 500, 500).difference(Point(0, 0).buffer(220, quad_segs=64)), "sq440", "test")
    ev = simulate(room, 510, 60.0, "RW", seed=306).events
    on = estimate(ev, TOPOLOGY, t_end=60.0, seed=306, motion="RW")
    off = estimate(ev, dataclasses.replace(TOPOLOGY, physical_components=False), t_end=60.0, seed=306, motion="RW")
    assert on.betti == off.betti and on.betti[0] >= 2
    assert REASON_SOCIAL in on.reasons and REASON_SOCIAL not in off.reasons and on.verdict == "undetermined"
    ev2 = two_rooms_events()
    phys = estimate(ev2, TOPOLOGY, t_end=60.0, seed=1, motion="RW")
    assert phys.betti[0] == 2 and REASON_SOCIAL not in phys.reasons


def test_agent_groups_keep_what_discarded_events_said():
    from swarm_topo_ros.topology.agent_groups import history_groups, join_labels
    from swarm_topo_ros.topology.event_store import EventStore

    rows = [(11, 0, 1), (12, 1, 2), (13, 0, 2), (14, 3, 4), (15, 4, 5), (16, 3, 5)]
    lab = join_labels(np.array([0, 1, 3, 4]), np.array([1, 2, 4, 5]))
    assert lab.size == 6 and len(set(lab[:3])) == 1 and len(set(lab[3:])) == 1 and lab[0] != lab[3]
    assert history_groups(lab, ev(rows), 0.05) == 2
    joined = join_labels(np.array([5]), np.array([2]), lab)  # one crossing, at any time, joins them for good
    assert history_groups(joined, ev(rows), 0.05) == 1
    assert history_groups(joined, ev(rows + [(17, 8, 9)] * 3), 0.05) == 2  # agents 8, 9: never seen
    assert history_groups(lab, ev(rows).in_window(100.0, 200.0), 0.05) == 0
    store = EventStore()
    store.add_one(5_000_000_000, 2, 3)
    for t, a, b in rows:
        store.add_one(int(t * 1e9), a, b)
    store.discard_before(10.0)  # the crossing at t = 5 s is gone from the events
    assert len(store.events(0.0, 5.0)) == 0
    assert history_groups(store.agent_labels(20.0), store.events(10.0, 20.0), 0.05) == 1
    fresh = EventStore()
    for t, a, b in rows + [(25, 2, 3)]:
        fresh.add_one(int(t * 1e9), a, b)
    assert history_groups(fresh.agent_labels(20.0), fresh.events(10.0, 20.0), 0.05) == 2  # not yet at 20 s


def test_the_run_history_makes_a_later_split_social():
    """Two groups that met before the window: the window's split alone looks physical, the history not."""
    from swarm_topo_ros.topology.agent_groups import run_labels
    from swarm_topo_ros.topology.pipeline import estimate

    rng = np.random.default_rng(0)
    rows = []
    for t in np.arange(20.0, 60.0, 0.1):  # two cliques of 12 agents meeting only inside
        g = int(rng.integers(2))
        a, b = rng.choice(12, 2, replace=False) + 12 * g
        rows.append((round(float(t), 1), int(a), int(b)))
    crossing = [(1.0, 0, 12)]
    events = ev(crossing + rows)
    apart = dataclasses.replace(TOPOLOGY, join_met_pieces=False)  # the sub-swarm rule alone
    alone = estimate(events, apart, t_end=60.0, seed=0, t_min=20.0, motion="RW")
    hist = estimate(events, apart, t_end=60.0, seed=0, t_min=20.0, motion="RW",
                    agent_labels=run_labels(events, 60.0))
    assert alone.betti[0] == 2 and REASON_SOCIAL not in alone.reasons
    assert hist.betti == alone.betti and REASON_SOCIAL in hist.reasons and hist.verdict == "undetermined"


def test_join_met_pieces_joins_the_pieces_of_one_group_and_keeps_separate_rooms():
    """``join_met_pieces``: two cliques that met once before the window make a complex in two pieces, one
    component of free space with the pieces' loops; two rooms nobody crossed stay two components."""
    from swarm_topo_ros.topology.agent_groups import run_labels
    from swarm_topo_ros.topology.pipeline import estimate

    join = dataclasses.replace(TOPOLOGY, join_met_pieces=True)
    apart = dataclasses.replace(TOPOLOGY, join_met_pieces=False)
    events = cliques_that_met()
    labels = run_labels(events, 60.0)
    before = estimate(events, apart, t_end=60.0, seed=0, t_min=20.0, motion="RW", agent_labels=labels)
    after = estimate(events, join, t_end=60.0, seed=0, t_min=20.0, motion="RW", agent_labels=labels)
    assert before.betti[0] == 2 and REASON_SOCIAL in before.reasons and before.n_components_kept == 2
    assert after.betti == (1, before.betti[1]) and REASON_SOCIAL not in after.reasons
    assert (REASON_PIECES_NO_LOOP in after.reasons) == (after.betti[1] == 0)
    assert int(np.isinf(after.barcode.h0[:, 1]).sum()) == 2  # the barcode still shows both pieces
    ev2 = two_rooms_events()
    assert estimate(ev2, join, t_end=60.0, seed=1, motion="RW", agent_labels=run_labels(ev2, 60.0)).betti[0] == 2


def test_one_group_of_agents_fixes_the_component_count_of_a_connected_complex():
    """``components_from_agent_groups``: the seed-306 room's split (a long finite H0 bar in one connected
    landmark complex, every agent in one group) is one component, its H1 bars judged alone; two separate
    rooms (two groups) and a complex in two pieces are judged as before."""
    from shapely.geometry import Point, box

    from swarm_topo_ros.sim.arena import make_arena
    from swarm_topo_ros.sim.run import simulate
    from swarm_topo_ros.topology.agent_groups import run_labels
    from swarm_topo_ros.topology.pipeline import estimate
    from swarm_topo_ros.topology.significance import ComponentBars, judge, known_components

    known = dataclasses.replace(TOPOLOGY, components_from_agent_groups=True, join_met_pieces=False)
    room = make_arena(box(-500, -500, 500, 500).difference(Point(0, 0).buffer(220, quad_segs=64)), "sq440", "test")
    ev_room = simulate(room, 510, 60.0, "RW", seed=306).events
    before = estimate(ev_room, TOPOLOGY, t_end=60.0, seed=306, motion="RW")
    after = estimate(ev_room, known, t_end=60.0, seed=306, motion="RW")
    assert before.betti[0] >= 2 and REASON_SOCIAL in before.reasons and before.n_components_kept == 1
    assert after.betti[0] == 1 and REASON_SOCIAL not in after.reasons
    # the H1 bars alone decide: the same as judging the one component's bars without its finite H0 bars
    bars = [ComponentBars.from_barcode(after.barcode)]
    alone = judge(known_components(bars), after.n_events_kept, after.n_landmarks, known)
    assert alone.betti == after.betti and known_components(bars)[0].h0.size == 0 < bars[0].h0.size
    ev2 = two_rooms_events()
    assert estimate(ev2, known, t_end=60.0, seed=1, motion="RW").betti[0] == 2
    events = cliques_that_met()
    pieces = estimate(events, known, t_end=60.0, seed=0, t_min=20.0, motion="RW", agent_labels=run_labels(events, 60.0))
    assert pieces.betti[0] == 2 and REASON_SOCIAL in pieces.reasons
