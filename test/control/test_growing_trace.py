"""A growing wall trace (confirmed only because its confirming window closed fewer circles) in the map and the
adaptive policy: a lower bound on the boundary circles, never a count of them."""
from swarm_topo_ros.control.adaptive import AdaptiveParams, AdaptivePolicy, Observation
from swarm_topo_ros.control.map_description import describe_map
from swarm_topo_ros.control.phase_record import PhaseRecord, betti_pair, verdict_of
from swarm_topo_ros.protocol.adaptive_loop import EXTEND, SWITCH, AdaptiveLoop


def ph(motion: str, betti: tuple[int, int], t_end: float, previous: tuple[int, int] | None = None) -> PhaseRecord:
    """A confident phase; ``previous``: its confirming window's Betti numbers."""
    return PhaseRecord(motion=motion, betti=betti, t_end=t_end, verdict=verdict_of(True), previous_betti=previous)


#: natural motion, walls, then a random walk that found one hole: the walls should show 2 circles
INTERIOR = [ph("NM", (1, 0), 100.0, (1, 0)), ph("WF", (1, 1), 200.0, (1, 1)), ph("RW", (1, 1), 400.0, (1, 1))]


def test_a_grown_trace_of_the_circles_the_interior_implies_does_not_vouch_for_it():
    trace = ph("WF", (2, 2), 500.0, (1, 1))
    grown = describe_map(INTERIOR + [trace])
    assert trace.grown and grown.consistent is None
    b = grown.claim("boundaries")
    assert b.value == 2 and b.phases == (3,) and "at least" in b.note and "still growing" in b.note
    assert "2 closed boundaries traced, at least (the trace was still growing)" in grown.text
    # the same trace confirmed by a window with its own Betti numbers is a count, and it corroborates
    count = ph("WF", (2, 2), 500.0, (2, 2))
    counted = describe_map(INTERIOR + [count])
    assert not count.grown and counted.consistent is True
    assert counted.claim("boundaries").note == "as the interior implies"
    # a counted trace after the grown one vouches as before
    later = [ph("WF", (2, 2), 500.0, (1, 1)), ph("RW", (1, 1), 600.0, (1, 1)), ph("WF", (2, 2), 700.0, (2, 2))]
    assert describe_map(INTERIOR + later).consistent


def test_a_grown_trace_with_more_circles_than_the_interior_implies_contradicts_it():
    # at least 3 circles where one hole implies 2: walls do not move, so the interior missed a hole
    m = describe_map(INTERIOR + [ph("WF", (3, 3), 500.0, (2, 2))])
    assert m.consistent is False and m.claim("boundaries").value == 3 and not m.confident


def test_a_grown_trace_is_no_witness_of_holes():
    # one random walk saw a hole; a counted trace of its two circles replicates it, a grown one does not
    base = [ph("NM", (1, 0), 100.0, (1, 0)), ph("RW", (1, 1), 200.0, (1, 1))]
    assert describe_map(base + [ph("WF", (2, 2), 300.0, (2, 2))]).claim("holes").confident
    assert not describe_map(base + [ph("WF", (2, 2), 300.0, (1, 1))]).claim("holes").confident


def test_the_policy_keeps_following_walls_while_the_trace_grows():
    p = AdaptivePolicy(AdaptiveParams(min_phase_wf=60, max_phase=400))
    for r in INTERIOR:
        p.end_phase(r.t_end, r.betti, True, None, r.previous_betti)
    assert p.motion() == "WF"
    t = 400.0
    for _ in range(8):  # stable, closed, two circles: but each a grown trace
        t += 10.0
        assert not p.observe(Observation(t, (2, 2), 400, 40.0, True, (1, 1)))
    # the trace stopped growing: the first barcode whose confirming window had the same circles ends it
    assert p.observe(Observation(t + 10.0, (2, 2), 400, 40.0, True, (2, 2)))


def test_the_loop_carries_the_confirming_window_into_its_records():
    fast = AdaptiveParams(min_phase=20.0, stable_updates=2, require_confident=False,
                          require_confident_map=False, max_duration=500.0)
    loop = AdaptiveLoop(fast, 10.0)
    assert loop.decide(10.0, (1, 0), 100, 10.0, "confident", None, [1, 0]).kind == EXTEND
    d = loop.decide(20.0, (1, 0), 100, 10.0, "confident", None, [1, 0])
    assert d.kind == SWITCH and d.ended.previous_betti == (1, 0) and not d.ended.grown
    assert d.ended.to_dict()["previous_betti"] == [1, 0]
    assert betti_pair([]) is None and betti_pair([2]) == (2, 0) and betti_pair((1, 1, 0)) == (1, 1)
