"""The topological map description and the adaptive switching policy (pure)."""
from swarm_topo_ros.control.adaptive import AdaptiveParams, AdaptivePolicy, Observation
from swarm_topo_ros.control.map_description import PhaseBetti, describe_map, map_matches
from swarm_topo_ros.sim.arena import builtin_arena


def test_table_two_as_in_the_paper_gives_the_papers_map():
    phases = [PhaseBetti("NM", (1, 0)), PhaseBetti("WF", (1, 1)), PhaseBetti("RW", (1, 1)),
              PhaseBetti("WF", (2, 2))]
    m = describe_map(phases)
    assert [r["holes"] for r in m.regions] == [0, 1]
    assert m.passages == 1 and m.boundary_components == 2 and m.consistent
    assert "narrow passage" in m.text
    assert map_matches(m, builtin_arena("d3").truth_map())
    assert not map_matches(m, builtin_arena("d2").truth_map())


def test_single_region_maps():
    m = describe_map([PhaseBetti("NM", (1, 1)), PhaseBetti("WF", (2, 2))])
    assert m.regions == [{"holes": 1}] and m.passages == 0 and m.consistent
    assert map_matches(m, builtin_arena("d2").truth_map())
    bad = describe_map([PhaseBetti("NM", (1, 0)), PhaseBetti("WF", (2, 2))])
    assert bad.consistent is False and not map_matches(bad, builtin_arena("d1").truth_map())
    assert describe_map([PhaseBetti("WF", (1, 1))]).regions == []


def test_an_undetermined_phase_gives_way_to_a_confident_one_of_its_kind():
    # seed 27 of the adaptive bench: an RW phase ended undetermined with (2, 5), a later one confident with (1, 1)
    phases = [PhaseBetti("NM", (1, 0), 100.0, True), PhaseBetti("WF", (1, 1), 200.0, True),
              PhaseBetti("RW", (2, 5), 300.0, False), PhaseBetti("WF", (2, 2), 400.0, True),
              PhaseBetti("RW", (1, 1), 500.0, True), PhaseBetti("WF", (2, 2), 600.0, True)]
    m = describe_map(phases)
    assert [r["holes"] for r in m.regions] == [0, 1] and m.passages == 1
    assert m.boundary_components == 2 and m.consistent and m.confident
    assert map_matches(m, builtin_arena("d3").truth_map())
    # the last wall phase counts even when undetermined: an earlier one saw less of the arena.  Seed 61 of the
    # adaptive bench: NM (1, 0), WF (1, 1), RW (1, 0), WF (2, 2)? gave "one region, 1 boundary (consistent)"
    # and ended the run when the first WF phase stood in for the last
    seed61 = describe_map([PhaseBetti("NM", (1, 0), 140.0, True), PhaseBetti("WF", (1, 1), 280.0, True),
                           PhaseBetti("RW", (1, 0), 380.0, True), PhaseBetti("WF", (2, 2), 530.0, False)])
    assert seed61.boundary_components == 2 and seed61.consistent is False and seed61.confident is False
    # confident phases whose walls contradict the interior (seed 80): not a map to stand behind either
    seed80 = describe_map([PhaseBetti("NM", (1, 0), 60.0, True), PhaseBetti("RW", (1, 1), 560.0, True),
                           PhaseBetti("WF", (1, 1), 710.0, True)])
    assert seed80.consistent is False and seed80.confident is False and "not confident" not in seed80.text
    # with no confident phase of a kind, the undetermined ones are all there is, and the map says so
    unsure = describe_map([PhaseBetti("NM", (1, 0), 100.0, True), PhaseBetti("RW", (1, 2), 200.0, False)])
    assert [r["holes"] for r in unsure.regions] == [0, 2] and unsure.confident is False
    assert "not confident" in unsure.text
    # verdicts unknown (None) weigh as confident: the old behaviour
    old = describe_map([PhaseBetti("NM", (1, 0)), PhaseBetti("RW", (2, 5)), PhaseBetti("RW", (1, 1))])
    assert [r["holes"] for r in old.regions] == [0, 5] and old.confident


def test_truth_maps_from_geometry():
    assert builtin_arena("d1").truth_map() == {"regions": [{"holes": 0}], "passages": 0}
    assert builtin_arena("d3").truth_map() == {"regions": [{"holes": 0}, {"holes": 1}], "passages": 1}


def _feed(policy, t0, n, betti, rate, dt=10.0, window=40.0):
    """Feed n barcodes from t0; returns the time of the first 'end phase' answer or None."""
    for k in range(1, n + 1):
        t = t0 + k * dt
        if policy.observe(Observation(t, betti, int(rate * window), window)):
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
    assert p.end_phase(400.0, (2, 2))  # consistent with 2 regions / 1 hole: done
    assert p.finished and p.map().passages == 1
    q = AdaptivePolicy()
    for k, (_motion, b) in enumerate(seq):
        q.end_phase(100.0 * (k + 1), b)
    assert not q.end_phase(400.0, (1, 1))  # inconsistent: keep exploring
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


def test_wall_following_after_random_walk_waits_until_it_confirms_the_interior():
    p = AdaptivePolicy(AdaptiveParams(min_phase_wf=60, max_phase=150))
    for t, b in ((40.0, (1, 0)), (150.0, (1, 1)), (300.0, (1, 1))):  # NM, WF, RW (a second region)
        p.end_phase(t, b)
    assert p.motion() == "WF"
    # (1, 1) is closed and stable but contradicts 2 regions / 1 hole: wait
    assert _feed(p, 300.0, 8, (1, 1), 10.0) is None
    assert _feed(p, 380.0, 5, (2, 2), 10.0) == 410.0  # confirms: third agreeing barcode
    assert p.end_phase(410.0, (2, 2)) and p.map().passages == 1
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
    q = run(False)  # the RW phase ended undetermined: a consistent map, but not one to stand behind
    assert not q.end_phase(400.0, (2, 2), True) and q.map().consistent and q.map().confident is False
    assert q.motion() == "RW"  # explores on
    assert run(False, require_confident_map=False).end_phase(400.0, (2, 2), True)
