"""A tiny real study through the process pool, through dask.distributed, and through the CLI.

Whatever runs the tasks, the Betti numbers must equal a direct serial
simulate + estimate with the same seeds.
"""
import dataclasses
import json

import pytest

from swarm_topo_ros import defaults
from swarm_topo_ros.defaults import Phase
from swarm_topo_ros.sim.arena import load_arena
from swarm_topo_ros.sim.run import simulate
from swarm_topo_ros.study.runner import run_study
from swarm_topo_ros.study.scenarios import StudyScenario, named_scenario
from swarm_topo_ros.study.tasks import make_plan, run_task
from swarm_topo_ros.topology.pipeline import estimate

AGENTS, DURATION, SEEDS, NL = 40, 30.0, [0, 1], [30, 60]


def base_topology():
    """The tuned defaults, with a small complex (n_l 60, nu 1) to keep the test fast."""
    return dataclasses.replace(defaults.TOPOLOGY, n_landmarks=NL[-1], nu=1)


def tiny_plan():
    return make_plan([named_scenario("case1", duration=DURATION)], SEEDS, {"agents": [AGENTS], "n_landmarks": NL},
                     topology=base_topology())


@pytest.fixture(scope="module")
def direct():
    """(seed, n_landmarks) -> betti of a direct serial simulate + estimate."""
    arena = load_arena("d1")
    out = {}
    for seed in SEEDS:
        ev = simulate(arena, AGENTS, DURATION, "NM", seed=seed).events
        for nl in NL:
            out[(seed, nl)] = list(estimate(ev, dataclasses.replace(base_topology(), n_landmarks=nl),
                                            t_end=DURATION, seed=seed, t_min=0.0, motion="NM").betti)
    return out


def betti_map(study):
    return {(r["seed"], r["parameters"]["n_landmarks"]): r["betti"] for r in study["runs"]}


@pytest.fixture(scope="module")
def pool_study():
    return run_study(tiny_plan(), workers=2)


def test_process_pool_matches_direct_serial_run(pool_study, direct):
    assert betti_map(pool_study) == direct
    assert len(pool_study["runs"]) == len(SEEDS) * len(NL)
    # the work really ran in other processes, one simulation per seed shared by both n_l settings
    import os
    assert all(t["pid"] != os.getpid() for t in pool_study["tasks"])
    assert len(pool_study["tasks"]) == len(SEEDS)
    for r in pool_study["runs"]:
        assert r["truth"] == [1, 0] and r["correct_vs_whole_arena"] == (r["betti"] == [1, 0])
        # correct: against what the swarm explored in the window used
        lo, hi = r["explored_b1_range"]
        assert r["correct"] == (r["betti"][0] == r["explored_truth"][0] and lo <= r["betti"][1] <= hi)
        assert r["verdict"] in ("confident", "undetermined") and 0.0 <= r["confidence"] <= 1.0
        # the window ends at the phase end and lies inside the longest window (its length from the events)
        longest = r["parameters"]["window"] or DURATION
        assert r["window_used"][1] == DURATION and r["window_used"][0] >= max(0.0, DURATION - longest) - 1e-9
    (base,) = [r for r in pool_study["tables"] if r["axis"] == "base"]
    assert base["n"] == len(SEEDS)
    base_runs = [r for r in pool_study["runs"] if r["parameters"]["n_landmarks"] == NL[-1]]
    assert base["k"] == sum(r["correct"] for r in base_runs)
    (all_row,) = [v for v in pool_study["verdicts"] if v["group"] == "all"]
    assert all_row["n"] == len(base_runs)
    assert all_row["p_confident"]["k"] == sum(r["verdict"] == "confident" for r in base_runs)


@pytest.mark.slow  # starts a Dask cluster: make test only, not the edit loop
def test_dask_local_cluster_gives_identical_results(pool_study):
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        study = run_study(tiny_plan(), dask=cluster.scheduler_address)
    assert betti_map(study) == betti_map(pool_study)
    strip = lambda rs: [{k: v for k, v in r.items() if k != "timings"} for r in rs]  # noqa: E731
    assert strip(study["runs"]) == strip(pool_study["runs"])
    assert study["tables"] == pool_study["tables"]
    assert study["config"]["executor"].startswith("dask.distributed")


def test_phases_are_estimated_at_their_ends_with_the_window_clipped_to_the_phase():
    arena = load_arena("d3")
    phases = (Phase("I", "NM", 0.0, 20.0), Phase("II", "WF", 20.0, 45.0))
    import shapely
    sc = StudyScenario("mini-switch", arena.name, arena.source, shapely.to_wkb(arena.geometry), 40, 45.0, phases,
                       switching=True, paper_betti=((1, 0), (1, 1)))
    plan = make_plan([sc], [3], topology=base_topology())
    res = run_task(plan.tasks[0])
    ev = simulate(arena, 40, 45.0, None, phases=phases, seed=3).events
    rI, rII = res["records"]
    assert defaults.TOPOLOGY.window is None or defaults.TOPOLOGY.window > 25.0
    # WF uses the whole window, clipped to the phase: max(t_start, t_end - window)
    assert rII["window_used"] == [20.0, 45.0]
    # NM: a window from the event stream, inside the phase
    assert rI["window_used"][1] == 20.0 and 0.0 <= rI["window_used"][0] < 20.0
    assert rII["betti"] == list(estimate(ev, dataclasses.replace(base_topology(), window=25.0), t_end=45.0,
                                         seed=3, t_min=20.0, motion="WF").betti)
    assert rII["n_events_window"] == len(ev.in_window(20.0, 45.0))
    assert (rI["truth"], rII["truth"]) == ([1, 1], [2, 2])
    # the swarm starts in the left octagon: what it explored in phase I has no hole
    assert rI["explored_truth"][1] == 0
    assert rI["correct_vs_paper"] == (rI["betti"] == [1, 0])


def study_main(argv):
    """``swarm-topo study ...`` without importing the other subcommands (they are not under test here)."""
    import argparse

    from swarm_topo_ros.cli import SUBCOMMANDS, study

    assert "study" in SUBCOMMANDS
    parser = argparse.ArgumentParser(prog="swarm-topo")
    study.add_parser(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    return args.func(args)


def test_cli_writes_results_tables_and_plots(tmp_path, capsys):
    out = tmp_path / "study"
    assert study_main(["study", "--scenario", "case1", "--duration", "20", "--agents", "30,40", "--n-landmarks", "30,60",
                 "--seeds", "2", "--workers", "2", "--find-minimum", "--n-events", "3000", "--nu", "1", "--out", str(out)]) == 0
    study = json.loads((out / "results.json").read_text())
    assert {r["agents"] for r in study["runs"]} == {30, 40, 150}  # other axes at the base, 150
    assert len(study["tasks"]) == 3 * 2  # (agents) x (seeds); n_l shares the base simulation
    assert study["config"]["sweeps"] == {"agents": [30, 40], "n_landmarks": [30, 60]}
    assert study["config"]["base"]["agents"] == {"case1": 150}
    assert {m["axis"] for m in study["minimum"]} == {"agents", "n_landmarks"}
    text = (out / "tables.md").read_text()
    assert "## P(correct) vs number of agents" in text and "agents = 30" in text
    assert "## Smallest value keeping P(correct) >= 0.95" in text
    assert (out / "p_correct_agents.png").stat().st_size > 5000
    assert (out / "p_correct_n_landmarks.png").exists()
    assert "P(correct) at the base setting" in capsys.readouterr().out
