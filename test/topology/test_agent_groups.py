"""Agent groups (topology/agent_groups.py) and the interior component rule (significance.check_components)."""
from __future__ import annotations

import dataclasses

import numpy as np

from swarm_topo_ros.defaults import TOPOLOGY
from swarm_topo_ros.events import Events
from swarm_topo_ros.topology.agent_groups import agent_groups
from swarm_topo_ros.topology.significance import REASON_SOCIAL, Significance, check_components


def ev(rows) -> Events:
    t, a, b = np.asarray(rows, dtype=np.float64).T
    return Events.from_arrays(t, a.astype(np.int64), b.astype(np.int64))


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


def test_the_pipeline_names_a_social_split_and_keeps_a_physical_one():
    """A single room from a clustered start, where the estimate splits the swarm (seed 306 of the
    held-out runs of docs/accuracy.md), against two separate rooms from a uniform start."""
    from shapely.geometry import MultiPolygon, Point, box

    from swarm_topo_ros.defaults import INIT
    from swarm_topo_ros.sim.arena import make_arena
    from swarm_topo_ros.sim.run import simulate
    from swarm_topo_ros.topology.pipeline import estimate

    room = make_arena(box(-500, -500, 500, 500).difference(Point(0, 0).buffer(220, quad_segs=64)), "sq440", "test")
    ev = simulate(room, 510, 60.0, "RW", seed=306).events
    on = estimate(ev, TOPOLOGY, t_end=60.0, seed=306, motion="RW")
    off = estimate(ev, dataclasses.replace(TOPOLOGY, physical_components=False), t_end=60.0, seed=306, motion="RW")
    assert on.betti == off.betti and on.betti[0] >= 2
    assert REASON_SOCIAL in on.reasons and REASON_SOCIAL not in off.reasons and on.verdict == "undetermined"
    two = make_arena(MultiPolygon([box(-500, -250, -50, 250), box(50, -250, 500, 250)]), "two-rooms", "test")
    ev2 = simulate(two, 240, 60.0, "RW", seed=1, init=dataclasses.replace(INIT, mode="uniform")).events
    phys = estimate(ev2, TOPOLOGY, t_end=60.0, seed=1, motion="RW")
    assert phys.betti[0] == 2 and REASON_SOCIAL not in phys.reasons
