"""The topological map description and the adaptive switching policy (pure)."""
from swarm_topo_ros.control.adaptive import AdaptiveParams, AdaptivePolicy, Observation
from swarm_topo_ros.control.map_description import describe_map, judge_map, map_matches
from swarm_topo_ros.control.phase_record import PhaseRecord, verdict_of
from swarm_topo_ros.sim.arena import builtin_arena
from swarm_topo_ros.sim.map_truth import map_truth


def ph(motion: str, betti: tuple[int, int], t_end: float = 0.0, confident: bool | None = None) -> PhaseRecord:
    """The record of a phase ended by an estimate (confident None: verdict not known)."""
    return PhaseRecord(motion=motion, betti=betti, t_end=t_end, verdict=verdict_of(confident))


D3 = {"components": 1, "holes": [1, 1], "boundaries": [2, 2], "rooms": 2}
D1 = {"components": 1, "holes": [0, 0], "boundaries": [1, 1], "rooms": 1}


def test_table_two_as_in_the_paper_gives_the_free_space_and_its_walls():
    phases = [ph("NM", (1, 0)), ph("WF", (1, 1)), ph("RW", (1, 1)),
              ph("WF", (2, 2))]
    m = describe_map(phases)
    assert (m.components, m.holes, m.boundaries) == (1, 1, 2) and m.consistent and m.confident
    # replicated: the random walk's hole and the wall-following trace of its wall after it
    assert m.claim("holes").phases == (2, 3) and m.claim("boundaries").phases == (3,)
    assert "narrow passages: not determined" in m.text and m.to_dict()["passages"] is None
    assert map_matches(m, D3) and map_matches(m, map_truth(builtin_arena("d3")))
    assert not map_matches(m, D1)
    assert judge_map(m, D1) == {"components": True, "holes": False, "boundaries": False}


def test_no_passage_from_the_order_in_which_holes_were_seen():
    # issue 20: a clustered NM phase saw no hole, a later RW two; the room has two pillars and no passage
    m = describe_map([ph("NM", (1, 0), 100.0, True), ph("RW", (1, 2), 250.0, True),
                      ph("WF", (1, 1), 400.0, True)])
    assert "passage" not in m.text.replace("narrow passages: not determined", "")
    # one random walk saw the two holes and the walls traced none of them: not replicated
    assert (m.components, m.holes) == (1, 2) and not m.confident and "not replicated" in m.text
    # the walls traced one circle of the three the interior implies: the rest are unknown, not a contradiction
    assert m.consistent is None and m.claim("boundaries").value == 1 and "not reached" in m.text
    room = {"components": 1, "holes": [2, 2], "boundaries": [3, 3], "rooms": 1}
    assert map_matches(m, room)
    # a second random walk replicates the holes
    m = describe_map([ph("NM", (1, 0), 100.0, True), ph("RW", (1, 2), 250.0, True),
                      ph("WF", (1, 1), 400.0, True), ph("RW", (1, 2), 550.0, True)])
    assert (m.components, m.holes) == (1, 2) and m.confident and m.claim("holes").phases == (1, 3)
    assert map_matches(m, room) and "passage" not in m.text.replace("narrow passages: not determined", "")


def walk(t_end: float, n_periodic: int, n_split: int, motion: str = "RW") -> PhaseRecord:
    """An interior phase ended by a confident (1, 1) with its periodic barcodes tallied."""
    return PhaseRecord(motion=motion, betti=(1, 1), t_end=t_end, verdict="confident", n_periodic=n_periodic,
                       n_split=n_split)


def test_a_passage_is_claimed_only_when_enough_random_walk_barcodes_split_the_free_space():
    # PASSAGE_SPLIT_SHARE of the random walks' periodic barcodes split: at least one passage, on their evidence
    m = describe_map([walk(100.0, 10, 10, "NM"), walk(250.0, 10, 2)])
    assert m.passages == 1 and m.to_dict()["passages"] == 1 and m.claim("passages").phases == (1,)
    assert m.claim("passages").confident
    assert "narrow passages: at least one (2 of 10 random-walk barcodes split the free space: RW to 250 s)" in m.text
    two_rooms, one_room = dict(D3), dict(D3, rooms=1)
    assert judge_map(m, two_rooms)["passages"] and map_matches(m, two_rooms)
    assert judge_map(m, one_room)["passages"] is False and not map_matches(m, one_room)
    # natural motion's splits do not count (it stays near the start), nor do too few of the walks'
    for phases in ([walk(100.0, 10, 10, "NM"), walk(250.0, 10, 1)], [walk(100.0, 10, 10, "NM")],
                   [walk(250.0, 0, 0)], [walk(250.0, 10, 1), walk(400.0, 11, 3)]):
        m = describe_map(phases)
        assert m.passages is None and m.claim("passages") is None and "narrow passages: not determined" in m.text
    # the share is over every random walk of the run; only the walks that split are its evidence
    m = describe_map([walk(250.0, 10, 1), walk(400.0, 10, 3), walk(550.0, 5, 0)])
    assert m.passages is None
    m = describe_map([walk(250.0, 10, 1), walk(400.0, 10, 3)])
    assert m.passages == 1 and m.claim("passages").phases == (0, 1)


def test_walls_that_show_more_circles_than_the_interior_contradict_it():
    bad = describe_map([ph("NM", (1, 0)), ph("WF", (2, 2))])
    assert bad.consistent is False and bad.confident is False and "contradicts" in bad.text
    assert not map_matches(bad, D3)  # the holes claim is wrong
    assert describe_map([ph("WF", (1, 1))]).claims == []
    # an open wall estimate (a component without a loop) is no boundary claim to stand on
    open_walls = describe_map([ph("RW", (1, 1)), ph("RW", (1, 1)), ph("WF", (2, 1))])
    assert open_walls.consistent is None and not open_walls.claim("boundaries").confident
    assert "not yet traced round" in open_walls.text and open_walls.confident


def test_confident_estimates_that_disagree_leave_the_claim_undetermined():
    # two confident random walks that disagree, with nothing else: neither is replicated
    m = describe_map([ph("NM", (1, 0), 80.0, True), ph("RW", (1, 1), 220.0, True),
                      ph("WF", (1, 1), 300.0, True), ph("RW", (1, 0), 400.0, True)])
    assert m.holes == 0 and m.claim("holes").against == (1,) and not m.claim("holes").confident
    assert m.confident is False and "another estimate saw more holes" in m.text
    # D3 seed 0 through the graph: the wall followers traced the hole's wall after the first walk saw it, so
    # the hole is replicated; the later walk's (1, 0) saw less of the arena and does not count against it
    d3 = describe_map([ph("NM", (1, 0), 80.0, True), ph("RW", (1, 1), 220.0, True),
                       ph("WF", (2, 2), 300.0, True), ph("RW", (1, 0), 400.0, True)])
    assert d3.holes == 1 and d3.claim("holes").phases == (1, 2) and d3.confident and map_matches(d3, D3)
    # walls do not move: a WF trace of the hole's wall before the walk that saw the hole witnesses it too
    # (D3 seed 0 in the closed loop: RW (1, 0), WF (2, 2), RW (1, 1))
    seed0 = describe_map([ph("NM", (1, 0), 80.0, True), ph("WF", (1, 1), 220.0, True), ph("RW", (1, 0), 290.0, True),
                          ph("WF", (2, 2), 440.0, True), ph("RW", (1, 1), 520.0, True)])
    assert seed0.holes == 1 and seed0.claim("holes").phases == (3, 4) and seed0.confident
    # an undetermined WF trace witnesses nothing
    assert not describe_map([ph("RW", (1, 1), 220.0, True), ph("WF", (2, 2), 300.0, False)]).confident
    # a single unreplicated estimate with more holes than a replicated claim leaves it undetermined
    # (session 11's held-out 3024: RW (1, 0), (1, 0), then (1, 1) in a room without holes)
    extra = describe_map([ph("RW", (1, 0), 260.0, True), ph("RW", (1, 0), 510.0, True),
                          ph("RW", (1, 1), 750.0, True)])
    assert extra.holes == 0 and extra.claim("holes").against == (2,) and not extra.confident
    # an earlier confident estimate with fewer holes saw less of the arena: it agrees
    grow = describe_map([ph("NM", (1, 0), 80.0, True), ph("RW", (1, 1), 220.0, True),
                         ph("RW", (1, 1), 420.0, True)])
    assert grow.claim("holes").against == () and grow.confident
    # a component count that grows contradicts: agents cannot reach a second physical component
    split = describe_map([ph("NM", (1, 0), 80.0, True), ph("RW", (2, 0), 220.0, True)])
    assert not split.claim("components").confident and split.confident is False


def test_an_undetermined_phase_gives_way_to_a_confident_one_of_its_kind():
    # seed 27 of the adaptive bench: an RW phase ended undetermined with (2, 5), a later one confident with (1, 1)
    phases = [ph("NM", (1, 0), 100.0, True), ph("WF", (1, 1), 200.0, True),
              ph("RW", (2, 5), 300.0, False), ph("WF", (2, 2), 400.0, True),
              ph("RW", (1, 1), 500.0, True), ph("WF", (2, 2), 600.0, True)]
    m = describe_map(phases)
    assert (m.components, m.holes, m.boundaries) == (1, 1, 2) and m.consistent and m.confident
    assert m.claim("holes").phases == (3, 4, 5) and m.claim("boundaries").phases == (5,)
    # an undetermined latest WF phase does not stand in: the latest confident closed one counts, but it ran
    # before the RW it would vouch for (so no corroboration), and the undetermined one closed more circles
    # than the holes imply (so the holes are in doubt)
    m2 = describe_map(phases[:5] + [ph("WF", (3, 3), 700.0, False)])
    assert m2.claim("boundaries").phases == (3,) and m2.consistent is None
    assert not m2.claim("holes").confident and m2.claim("holes").against == (5,) and not m2.confident
    assert "traced before it" in m2.text
    # one that traced the same circles adds no doubt, and is no witness (undetermined); the confident WF (2, 2)
    # before the RW witnesses the hole (walls do not move) but does not vouch for the walls being all traced
    m3 = describe_map(phases[:5] + [ph("WF", (2, 2), 700.0, False)])
    assert m3.consistent is None and m3.claim("holes").against == () and m3.confident
    assert m3.claim("holes").phases == (3, 4)
    # a confident WF at any time with more circles contradicts: walls do not move
    m4 = describe_map(phases[:1] + [ph("WF", (3, 3), 200.0, True), ph("RW", (1, 1), 300.0, True)])
    assert m4.consistent is False and m4.boundaries == 3 and not m4.confident
    # an undetermined latest interior phase is not replaced by an earlier confident one that saw less: tuning
    # arena 7 (2 rooms, 2 holes) ended on NM (1, 0) to 40 s "confident" when it was
    later = describe_map([ph("NM", (1, 0), 40.0, True), ph("RW", (1, 2), 300.0, False)])
    assert later.holes == 0 and later.claim("holes").against == (1,) and not later.confident
    assert "another estimate saw more holes" in later.text
    # a later undetermined estimate with fewer holes does not count against a confident one (tuning arena 6)
    kept = describe_map([ph("RW", (1, 2), 300.0, True), ph("RW", (1, 2), 490.0, True),
                         ph("RW", (1, 1), 790.0, False)])
    assert kept.holes == 2 and kept.confident
    # with no confident interior phase, the latest one is all there is, and the map says so
    unsure = describe_map([ph("NM", (1, 0), 100.0, False), ph("RW", (1, 2), 200.0, False)])
    assert unsure.holes == 2 and unsure.confident is False and "not confident" in unsure.text
    # verdicts unknown (None) weigh as confident: then (2, 5) and (1, 1) disagree
    old = describe_map([ph("NM", (1, 0)), ph("RW", (2, 5)), ph("RW", (1, 1))])
    assert (old.components, old.holes) == (1, 1) and old.claim("holes").against == (1,) and not old.confident


def test_the_holes_claim_states_its_resolution_and_is_judged_at_it_on_request():
    """The estimate's persistence threshold sets the smallest hole it resolves (topology/hole_resolution.py)."""
    from swarm_topo_ros.defaults import EXPLORED, TOPOLOGY

    ref = TOPOLOGY.resolution_reference_threshold
    big = [PhaseRecord(motion="RW", betti=(1, 0), t_end=300.0, verdict="confident", threshold=1.75 * ref)]
    m = describe_map(big)
    assert m.hole_resolution == 1.75 * EXPLORED.resolved_hole_diameter == 350.0
    assert "0 holes of at least 350 mm" in m.text and m.to_dict()["hole_resolution_mm"] == 350.0
    # a room with one 300 mm hole: wrong at the product's 200 mm, right at the 350 mm the map states
    room = {"components": 1, "holes": [1, 1], "boundaries": [2, 2], "rooms": 1, "hole_diameters": [300.0]}
    assert not map_matches(m, room) and map_matches(m, room, stated=True)
    assert judge_map(m, room, stated=True) == {"components": True, "holes": True}
    # a 400 mm hole is one the map says it resolves: wrong either way
    assert not map_matches(m, {**room, "hole_diameters": [400.0]}, stated=True)
    # a small arena's estimate resolves no finer than the datasheet showed; an unknown threshold states none
    small = describe_map([PhaseRecord(motion="RW", betti=(1, 1), verdict="confident", threshold=0.5 * ref)])
    assert small.hole_resolution == EXPLORED.resolved_hole_diameter
    assert describe_map([ph("RW", (1, 1), 10.0, True)]).hole_resolution is None


def test_truth_maps_from_geometry():
    assert builtin_arena("d1").truth_map() == {"regions": [{"holes": 0}], "passages": 0}
    assert builtin_arena("d3").truth_map() == {"regions": [{"holes": 0}, {"holes": 1}], "passages": 1}
    assert {k: v for k, v in map_truth(builtin_arena("d3")).items() if k in D3} == D3


def _feed(policy, t0, n, betti, rate, dt=10.0, window=40.0, confident=True):
    """Feed n barcodes from t0; returns the time of the first 'end phase' answer or None."""
    for k in range(1, n + 1):
        t = t0 + k * dt
        if policy.observe(Observation(t, betti, int(rate * window), window, confident=confident)):
            return t
    return None


def test_policy_waits_for_stable_barcode_and_rate_then_switches():
    p = AdaptivePolicy(AdaptiveParams(stable_updates=3, rate_tolerance=0.1, min_phase=30, max_phase=150))
    assert p.motion() == "NM"
    # changing Betti numbers: no switch
    for k, b in enumerate([(1, 0), (2, 0), (1, 0), (3, 0)]):
        assert not p.observe(Observation(10.0 * (k + 1), b, 400, 40.0))
    # stable Betti numbers and a stable rate: switch at the third agreeing barcode
    assert _feed(p, 40.0, 5, (1, 0), 10.0) == 70.0
    assert not p.end_phase(70.0, (1, 0))
    assert p.motion() == "WF" and p.phase_start == 70.0


def test_policy_does_not_switch_while_the_rate_still_falls_but_at_max_phase():
    p = AdaptivePolicy(AdaptiveParams(stable_updates=3, rate_tolerance=0.1, min_phase=30, max_phase=100))
    for k in range(1, 10):
        t = 10.0 * k
        ends = p.observe(Observation(t, (1, 0), int(4000 / k), 40.0))  # rate keeps falling
        if t < 100:
            assert not ends
        else:
            assert ends


def test_policy_sequence_and_end_when_walls_confirm_interior():
    p = AdaptivePolicy()
    seq = [("NM", (1, 0)), ("WF", (1, 1)), ("RW", (1, 1))]
    for k, (motion, b) in enumerate(seq):
        assert p.motion() == motion
        assert not p.end_phase(100.0 * (k + 1), b)
    assert p.motion() == "WF"
    assert p.end_phase(400.0, (2, 2))  # 2 circles, as 1 component with 1 hole implies: done
    assert p.finished and (p.map().holes, p.map().boundaries) == (1, 2)
    q = AdaptivePolicy()
    for k, (_motion, b) in enumerate(seq):
        q.end_phase(100.0 * (k + 1), b)
    assert not q.end_phase(400.0, (1, 1))  # 1 of the 2 circles: keep exploring
    assert q.motion() == "RW" and q.motion(5) == "WF"


def _to_motion(policy, motion, t):
    """End phases (with dummy Betti numbers) until ``motion`` is current; returns its start time."""
    while policy.motion() != motion:
        policy.end_phase(t, (1, 0))
        t += 10.0
    return policy.phase_start


def test_wall_following_phase_waits_min_phase_wf_even_when_stable():
    p = AdaptivePolicy(AdaptiveParams(min_phase=30, min_phase_wf=60, max_phase=150))
    t0 = _to_motion(p, "WF", 40.0)
    # a closed, stable boundary from the first barcode on: not before 60 s into the phase
    assert _feed(p, t0, 12, (1, 1), 10.0) == t0 + 60.0


def test_wall_following_phase_goes_on_while_a_component_has_no_loop():
    p = AdaptivePolicy(AdaptiveParams(min_phase_wf=60, max_phase=150))
    t0 = _to_motion(p, "WF", 40.0)
    # (1, 0) is stable but open (a wall not yet traced round): only max_phase ends it
    assert _feed(p, t0, 20, (1, 0), 10.0) == t0 + 150.0
    q = AdaptivePolicy(AdaptiveParams(min_phase_wf=60, max_phase=150))
    t0 = _to_motion(q, "WF", 40.0)
    assert _feed(q, t0, 5, (2, 1), 10.0) is None  # two components, one loop: still open
    assert _feed(q, t0 + 50.0, 10, (2, 2), 10.0) == t0 + 80.0  # closed: third agreeing barcode
    r = AdaptivePolicy(AdaptiveParams(min_phase_wf=60, max_phase=150, closed_boundary=False))
    t0 = _to_motion(r, "WF", 40.0)
    assert _feed(r, t0, 12, (1, 0), 10.0) == t0 + 60.0  # rule off: stable is enough


def test_random_walk_phase_waits_min_phase_rw_and_nm_only_min_phase():
    p = AdaptivePolicy(AdaptiveParams(min_phase=30, min_phase_rw=70, max_phase=150))
    assert _feed(p, 0.0, 10, (1, 0), 10.0) == 30.0  # NM: min_phase and 3 agreeing barcodes
    t0 = _to_motion(p, "RW", 30.0)
    assert _feed(p, t0, 12, (1, 1), 10.0) == t0 + 70.0
    # the rate test is off by default: a rate that keeps falling does not hold the NM phase
    q = AdaptivePolicy()
    ends = [q.observe(Observation(10.0 * k, (1, 0), int(4000 / k), 40.0)) for k in range(1, 6)]
    assert ends == [False, False, True, True, True]


def test_random_walk_phase_may_last_max_phase_rw_and_the_others_max_phase():
    p = AdaptivePolicy(AdaptiveParams(max_phase=100, max_phase_rw=200))
    # undetermined barcodes never end a phase early: only the phase's longest length does
    assert p.max_phase() == 100.0 and _feed(p, 0.0, 30, (1, 0), 10.0, confident=False) == 100.0  # NM
    p.end_phase(100.0, (1, 0))
    assert _feed(p, 100.0, 30, (1, 0), 10.0, confident=False) == 200.0  # WF
    p.end_phase(200.0, (1, 1))
    assert p.motion() == "RW" and p.max_phase() == 200.0
    assert _feed(p, 200.0, 30, (1, 0), 10.0, confident=False) == 400.0


def test_wall_following_after_random_walk_waits_until_it_confirms_the_interior():
    p = AdaptivePolicy(AdaptiveParams(min_phase_wf=60, max_phase=150))
    for t, b in ((40.0, (1, 0)), (150.0, (1, 1)), (300.0, (1, 1))):  # NM, WF, RW (a hole the NM phase had not seen)
        p.end_phase(t, b)
    assert p.motion() == "WF"
    # (1, 1) is closed and stable but 1 of the 2 circles 1 hole implies: wait
    assert _feed(p, 300.0, 8, (1, 1), 10.0) is None
    assert _feed(p, 380.0, 5, (2, 2), 10.0) == 410.0  # confirms: third agreeing barcode
    assert p.end_phase(410.0, (2, 2)) and p.map().consistent
    q = AdaptivePolicy(AdaptiveParams(min_phase_wf=60, max_phase=150, wait_to_confirm=False))
    for t, b in ((40.0, (1, 0)), (150.0, (1, 1)), (300.0, (1, 1))):
        q.end_phase(t, b)
    assert _feed(q, 300.0, 8, (1, 1), 10.0) == 360.0  # off: stable and closed is enough
    r = AdaptivePolicy(AdaptiveParams(min_phase_wf=60, max_phase=150))
    r.end_phase(40.0, (1, 0))  # the first WF phase has nothing to confirm
    assert _feed(r, 40.0, 8, (1, 1), 10.0) == 100.0


def test_a_run_ends_only_on_a_map_of_confident_phases():
    def run(confident_rw: bool, **kw) -> AdaptivePolicy:
        p = AdaptivePolicy(AdaptiveParams(**kw))
        for k, (b, ok) in enumerate([((1, 0), True), ((1, 1), True), ((1, 1), confident_rw)]):
            assert not p.end_phase(100.0 * (k + 1), b, ok)
        return p
    p = run(True)
    assert p.end_phase(400.0, (2, 2), True) and p.map().confident
    q = run(False)  # the RW phase ended undetermined: the claim rests on NM's (1, 0), which RW's hole puts in doubt
    assert not q.end_phase(400.0, (2, 2), True) and q.map().consistent is False and q.map().confident is False
    assert q.motion() == "RW"  # explores on
    # no interior phase confident: the walls agree with the latest, but only the option off ends the run on it
    r = AdaptivePolicy(AdaptiveParams(require_confident_map=False))
    for k, b in enumerate([(1, 1), (1, 1), (1, 1)]):
        assert not r.end_phase(100.0 * (k + 1), b, False)
    assert r.end_phase(400.0, (2, 2), True) and r.map().consistent and r.map().confident is False


def test_a_map_without_a_random_walk_is_not_confident():
    # Table II phase I in D3: natural motion from the cluster sees the start room only, (1, 0), confident
    m = describe_map([ph("NM", (1, 0), 100.0, True), ph("WF", (1, 1), 250.0, True)])
    assert (m.components, m.holes) == (1, 0) and m.consistent and m.confident is False
    assert "no random walk has explored beyond the start" in m.text
    assert describe_map([ph("NM", (1, 0), 100.0, True), ph("RW", (1, 0), 200.0, True),
                         ph("RW", (1, 0), 300.0, True)]).confident


def test_a_sequence_of_one_motion_repeats_it():
    """``--adaptive sequence=RW`` (the launcher accepts any non-empty sequence): every later phase is a random
    walk, where the third phase once raised IndexError."""
    p = AdaptivePolicy(AdaptiveParams(sequence=("RW",)))
    assert [p.motion(i) for i in range(5)] == ["RW"] * 5
