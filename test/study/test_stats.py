"""Pure logic of the accuracy study: Wilson intervals, aggregation, minimum search, plan."""
import dataclasses

import pytest

from swarm_topo_ros import defaults
from swarm_topo_ros.study.scenarios import named_scenario
from swarm_topo_ros.study.stats import aggregate, find_minimum, outcomes, wilson_interval, with_all_phases
from swarm_topo_ros.study.tasks import make_plan

BASE = {"n_events": 3000, "n_landmarks": 100, "nu": 1, "window": 80.0, "min_persistence_fraction": 0.25}


@pytest.mark.parametrize("k, n, lo, hi", [
    # Newcombe (1998), Stat. Med. 17:857, Table I, method 3 (Wilson score without continuity correction)
    (81, 263, 0.2553, 0.3662),
    (15, 148, 0.0624, 0.1605),
    (0, 20, 0.0, 0.1611),
    (1, 29, 0.0061, 0.1718),
    # z = 1.96: k = n gives lo = n / (n + z^2); k = n/2 is symmetric about 0.5
    (20, 20, 0.8389, 1.0),
    (10, 20, 0.2993, 0.7007),
])
def test_wilson_interval_known_values(k, n, lo, hi):
    a, b = wilson_interval(k, n)
    assert a == pytest.approx(lo, abs=5e-5)
    assert b == pytest.approx(hi, abs=5e-5)


def test_wilson_interval_edges():
    assert wilson_interval(0, 0) == (0.0, 1.0)
    lo, hi = wilson_interval(3, 10)
    assert lo < 0.3 < hi
    with pytest.raises(ValueError):
        wilson_interval(5, 4)


def rec(scenario, seed, correct, agents=150, phase=None, phase_index=0, paper_ok=None, **params):
    p = {**BASE, **params}
    truth = [1, 1]
    return {"scenario": scenario, "phase": phase, "phase_index": phase_index, "motion": "NM", "agents": agents,
            "seed": seed, "parameters": p, "betti": truth if correct else [2, 0], "truth": truth,
            "correct": correct, "paper_betti": None if paper_ok is None else ([2, 0] if paper_ok != correct else truth),
            "correct_vs_paper": paper_ok, "arena": "builtin:d2", "duration": 100.0}


def rows_by(rows, **kw):
    return [r for r in rows if all(r[k] == v for k, v in kw.items())]


def test_aggregate_hand_made_results():
    recs = [rec("case2", s, ok) for s, ok in enumerate([True, True, True, False])]          # base: 3/4
    recs += [rec("case2", s, s == 0, n_landmarks=50) for s in range(4)]                        # n_l 50: 1/4
    recs += [rec("case2", s, True, agents=50) for s in range(2)]                               # agents 50: 2/2
    recs += [rec("case2", 9, False, agents=50, n_landmarks=50)]  # not at base on any axis: ignored
    rows = aggregate(recs, {"case2": 150}, BASE, {"agents": [50, 150], "n_landmarks": [50, 100]})
    (base,) = rows_by(rows, axis="base")
    assert (base["k"], base["n"], base["p"]) == (3, 4, 0.75)
    assert (base["lo"], base["hi"]) == pytest.approx(wilson_interval(3, 4))
    nl = {r["value"]: (r["k"], r["n"]) for r in rows_by(rows, axis="n_landmarks")}
    assert nl == {50: (1, 4), 100: (3, 4)}
    ag = {r["value"]: (r["k"], r["n"]) for r in rows_by(rows, axis="agents")}
    assert ag == {50: (2, 2), 150: (3, 4)}
    assert [r["axis"] for r in rows] == ["base", "agents", "agents", "n_landmarks", "n_landmarks"]


def test_aggregate_phases_all_row_and_paper_reference():
    recs = []
    for s in range(3):
        recs.append(rec("switching", s, True, phase="I", phase_index=0, agents=250, paper_ok=False))
        recs.append(rec("switching", s, s != 2, phase="II", phase_index=1, agents=250, paper_ok=s != 2))
    rows = aggregate(recs, {"switching": 250}, BASE, {})
    got = {(r["phase"], r["reference"]): (r["k"], r["n"]) for r in rows}
    assert got[("I", "truth")] == (3, 3)
    assert got[("I", "paper")] == (0, 3)
    assert got[("II", "truth")] == (2, 3)
    assert got[("all", "truth")] == (2, 3)
    assert got[("all", "paper")] == (0, 3)
    assert [r["phase"] for r in rows if r["reference"] == "truth"] == ["I", "II", "all"]
    allrec = [r for r in with_all_phases(recs) if r["phase"] == "all"]
    assert len(allrec) == 3 and [r["correct"] for r in sorted(allrec, key=lambda r: r["seed"])] == [True, True, False]


def test_outcomes_counts_betti_at_base():
    recs = [rec("case2", s, ok) for s, ok in enumerate([True, False, False])] + [rec("case2", 7, True, nu=2)]
    (o,) = outcomes(recs, {"case2": 150}, BASE)
    assert o["counts"] == [[[2, 0], 2], [[1, 1], 1]]


def test_find_minimum_keeps_threshold_for_all_larger_values():
    def row(v, k, n=20):
        return {"axis": "agents", "scenario": "case2", "phase": "-", "reference": "truth", "value": v, "k": k,
                "n": n, "p": k / n, "lo": 0.0, "hi": 1.0}
    rows = [row(50, 5), row(100, 19), row(150, 18), row(200, 20), row(250, 19)]
    (m,) = find_minimum(rows)
    assert m["minimum"] == 200          # 100 passes but 150 fails: not "kept"
    assert m["first_pass"] == 100
    assert m["at_minimum"]["k"] == 20
    (m,) = find_minimum([row(50, 20), row(100, 10)])
    assert m["minimum"] is None and m["first_pass"] == 50


def test_plan_shares_simulations_between_topology_settings():
    sc = named_scenario("case2")
    base = dataclasses.replace(defaults.TopologyParams(), n_landmarks=100, nu=1)  # independent of tuned defaults
    plan = make_plan([sc], [0, 1, 2], {"agents": [50, sc.agents], "n_landmarks": [50, 100, 150], "nu": [1, 2]},
                     topology=base)
    # one simulation per (agents, seed); topology settings only at the base number of agents
    assert len(plan.tasks) == 2 * 3
    base_tasks = [t for t in plan.tasks if t.agents == sc.agents]
    other = [t for t in plan.tasks if t.agents == 50]
    assert all(len(t.settings) == 4 for t in base_tasks)  # base (n_l 100, nu 1), n_l 50, n_l 150, nu 2
    assert base_tasks[0].settings[0] == base
    assert dataclasses.replace(base, nu=2) in base_tasks[0].settings
    assert all(t.settings == (base,) for t in other)
    assert plan.sweeps == {"agents": [50, sc.agents], "n_landmarks": [50, 100, 150], "nu": [1, 2]}


def test_plan_single_value_sets_the_base_and_reads_defaults_at_call_time(monkeypatch):
    sc = named_scenario("case1")
    plan = make_plan([sc], [0], {"agents": [40], "n_landmarks": [60]})
    assert plan.sweeps == {} and plan.base_agents == {"case1": 40}
    assert plan.base_topology == dataclasses.replace(defaults.TOPOLOGY, n_landmarks=60)
    monkeypatch.setattr(defaults, "TOPOLOGY", dataclasses.replace(defaults.TOPOLOGY, nu=2))
    monkeypatch.setattr(defaults, "PAPER_CASES", {**defaults.PAPER_CASES,
                                                  1: dataclasses.replace(defaults.PAPER_CASES[1], agents=77)})
    plan = make_plan([named_scenario("case1")], [0])
    assert plan.base_topology.nu == 2 and plan.base_agents == {"case1": 77}


def test_switching_scenario_follows_table_ii():
    sc = named_scenario("switching")
    assert sc.switching and sc.arena_name == "d3" and sc.agents == defaults.TABLE_II_AGENTS
    assert [p.motion for p in sc.phases] == [p.motion for p in defaults.TABLE_II_PHASES]
    assert sc.duration == defaults.TABLE_II_PHASES[-1].t_end
    # truth from the geometry: region (1 component, 1 hole) for NM/RW, boundary (2 rings) for WF
    assert sc.truth() == ((1, 1), (2, 2), (1, 1), (2, 2))
    assert sc.paper_betti == defaults.TABLE_II_PAPER_BETTI
    with pytest.raises(ValueError):
        named_scenario("switching", duration=50)
    with pytest.raises(ValueError):
        named_scenario("case9")


@pytest.mark.parametrize("n", [1, 3, 7, 20, 29, 263])
def test_wilson_interval_holds_p_without_rounding_errors(n):
    for k in range(n + 1):
        lo, hi = wilson_interval(k, n)
        assert 0.0 <= lo <= k / n <= hi <= 1.0
    assert wilson_interval(0, n)[0] == 0.0 and wilson_interval(n, n)[1] == 1.0


def test_verdicts_report_the_unambiguous_and_ambiguous_arenas_apart():
    from swarm_topo_ros.study.stats import AMBIGUOUS, UNAMBIGUOUS, verdict_table

    recs = [{**rec("gen1", s, True), "verdict": "confident", "unambiguous": True} for s in range(3)]
    recs += [{**rec("gen2", s, s == 0), "verdict": "confident", "unambiguous": False} for s in range(2)]
    rows = {r["group"]: r for r in verdict_table(recs, {"gen1": 150, "gen2": 150}, BASE)}
    assert rows[UNAMBIGUOUS]["p_correct_given_confident"]["k"] == 3 and rows[UNAMBIGUOUS]["n"] == 3
    assert rows[AMBIGUOUS]["p_correct"]["k"] == 1 and rows[AMBIGUOUS]["n"] == 2
    assert rows["all"]["n"] == 5
    assert [r["group"] for r in verdict_table(recs, {"gen1": 150, "gen2": 150}, BASE)][-2:] == [AMBIGUOUS, UNAMBIGUOUS]


def test_the_base_table_prints_the_accepted_range_next_to_the_truth():
    from swarm_topo_ros.study.report import base_table, phase_info

    recs = [{**rec("gen3", 0, True), "truth": [1, 2], "explored_truth": [1, 2], "explored_b1_range": [1, 2],
             "unambiguous": False},
            {**rec("gen3", 1, True), "truth": [1, 2], "explored_truth": [1, 1], "explored_b1_range": [1, 1],
             "unambiguous": False}]
    info = phase_info(recs)
    assert info[("gen3", "-")]["accepted"] == "(1, 1..2); (1, 1) (ambiguous)"
    rows = aggregate(recs, {"gen3": 150}, BASE, {})
    line = [x for x in base_table(rows, [], info) if x.startswith("| gen3")][0]
    assert "| (1, 2) | (1, 1..2); (1, 1) (ambiguous) |" in line
