"""The map-level study (study/map_study.py): trials, one real run, the table, the CLI."""
from __future__ import annotations

import json
import subprocess
import sys

from swarm_topo_ros.study.map_study import MapTrial, d3_trials, map_markdown, map_table, map_trials, run_map_trial
from swarm_topo_ros.study.stats import wilson_interval


def test_trials_cycle_rooms_then_holes_and_d3_has_its_own():
    ts = map_trials(1000, 12, [0, 1])
    assert len(ts) == 24 and [t.task_id for t in ts] == list(range(24))
    assert [(t.regions, t.holes) for t in ts[::2]] == [(1 + k % 3, (k // 3) % 4) for k in range(12)]
    assert all(t.min_hole == 250.0 and t.max_duration == 900.0 for t in ts)
    (d3,) = d3_trials([7], 300.0, first_id=24)
    assert (d3.task_id, d3.arena_seed, d3.seed, d3.max_duration) == (24, -1, 7, 300.0)


def test_one_trial_is_a_real_adaptive_run_judged_claim_by_claim():
    r = run_map_trial(MapTrial(0, 3, 1, 0, 2, max_duration=60.0))  # 558 mm, 125 agents, no hole
    assert r["agents"] == 125 and r["unambiguous"] and r["hole_diameters"] == []
    assert r["sim_time"] == 60.0 and r["phases"] and r["phases"][-1][2] == 60.0
    assert r["truth"]["holes"] == [0, 0] and r["truth"]["rooms"] == 1
    assert r["map"]["passages"] is None and "passages" not in r["wrong_claims"]
    assert r["correct"] == (r["wrong_claims"] == [] and r["map"]["holes"] is not None)
    assert r["confident"] == bool(r["map"]["confident"])
    # every periodic barcode, one per 10 s, the phase ends among them with the same Betti numbers
    bcs = r["barcodes"]
    assert [b[0] for b in bcs] == [10.0 * k for k in range(1, 7)]
    assert all(b[1] in ("NM", "WF", "RW") and b[3] in ("confident", "undetermined") for b in bcs)
    assert all((b[3] == "confident") == (b[6] == []) for b in bcs)
    at = {b[0]: b for b in bcs}
    assert all(at[p[2]][1] == p[0] and at[p[2]][2] == p[1] and at[p[2]][3] == p[3] for p in r["phases"])
    json.dumps(r, allow_nan=False)


def _rec(confident: bool, correct: bool, unambiguous: bool = True, t: float | None = 300.0, wrong=(),
         stated: bool | None = None, resolution: float | None = 200.0, rooms: int = 1,
         passages: int | None = None) -> dict:
    return {"confident": confident, "correct": correct, "unambiguous": unambiguous,
            "t_confident": t if confident else None, "wrong_claims": list(wrong),
            "correct_stated": correct if stated is None else stated, "truth": {"rooms": rooms},
            "map": {"hole_resolution_mm": resolution, "passages": passages}}


def test_the_table_counts_with_wilson_intervals_and_sets_apart_ambiguous_arenas():
    recs = [_rec(True, True, t=100.0, rooms=2, passages=1), _rec(True, True, t=300.0, rooms=3),
            _rec(True, False, wrong=["holes"], stated=True, resolution=400.0),
            _rec(False, False, wrong=["holes", "boundaries"]), _rec(False, True, unambiguous=False),
            {"error": "no valid draw", "seed": 0}]
    rows = map_table(recs)
    assert [r["set"] for r in rows] == ["all", "unambiguous", "ambiguous"]
    a = rows[0]
    assert a["n"] == 5 and (a["confident"]["k"], a["confident"]["n"]) == (3, 5)
    assert (a["correct_given_confident"]["k"], a["correct_given_confident"]["n"]) == (2, 3)
    assert a["correct"]["k"] == 3 and a["correct_and_confident"]["k"] == 2
    # the map that missed a hole under the 400 mm it stated is right at its stated resolution
    assert (a["stated_correct_given_confident"]["k"], a["stated_correct_given_confident"]["n"]) == (3, 3)
    assert a["resolution_median"] == 200.0
    assert (a["confident"]["lo"], a["confident"]["hi"]) == wilson_interval(3, 5)
    assert a["t_confident_median"] == 300.0 and a["wrong_claims"] == {"components": 0, "holes": 2, "boundaries": 1,
                                                                      "passages": 0}
    assert rows[1]["n"] == 4 and rows[2]["n"] == 1
    assert (a["passage_multi_room"]["k"], a["passage_multi_room"]["n"]) == (1, 2)
    assert (a["passage_single_room"]["k"], a["passage_single_room"]["n"]) == (0, 3)
    text = map_markdown(rows, "title")
    assert "| all | 5 | 3/5 [" in text and "| 0 / 2 / 1 / 0 | 1/2 [" in text and "| 0/3 [0.00," in text


def test_the_cli_runs_the_map_study_and_refuses_mixing_it(tmp_path):
    cmd = [sys.executable, "-m", "swarm_topo_ros.cli", "study", "--scenario", "generated-map", "--arenas", "1",
           "--first-arena", "3", "--seeds", "1", "--duration", "40", "--workers", "0", "--out", str(tmp_path)]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    runs = json.loads((tmp_path / "results.json").read_text())["runs"]
    assert len(runs) == 1 and runs[0]["arena"].startswith("generator:seed=3,") and runs[0]["sim_time"] == 40.0
    assert "| all | 1 |" in (tmp_path / "tables.md").read_text() and "confident map" in r.stdout
    bad = subprocess.run(cmd[:5] + ["generated-map,case1", "--out", str(tmp_path)], capture_output=True, text=True,
                         timeout=60)
    assert bad.returncode == 2 and "give it alone" in bad.stderr and "Traceback" not in bad.stderr


def test_a_trial_can_vote_over_witness_subsamples():
    """subsamples = 3 reaches every estimate of the run: a barcode undetermined only for want of a majority
    says so, and the record carries the setting."""
    r = run_map_trial(MapTrial(0, 3, 1, 0, 2, max_duration=60.0, subsamples=3))
    assert (r["subsamples"], r["subsample_quorum"]) == (3, None) and r["sim_time"] == 60.0
    one = run_map_trial(MapTrial(0, 3, 1, 0, 2, max_duration=60.0))
    assert one["subsamples"] == 1
    voted, single = ({x for b in rec["barcodes"] for x in b[6]} for rec in (r, one))
    # this seed's single subsamples are inside the band at 40-50 s; voting replaces the band by the vote
    assert "features not separated from noise" in single and "features not separated from noise" not in voted
    assert "no majority of the window's subsamples agree" in voted
    assert [b[0] for b in r["barcodes"]] == [b[0] for b in one["barcodes"]]


def test_the_bench_refuses_an_impossible_quorum(tmp_path):
    from bench_support import BENCH

    cmd = [sys.executable, str(BENCH / "map_study.py"), "--subsamples", "3", "--subsample-quorum", "5",
           "--out", str(tmp_path / "x.json")]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "subsample_quorum must be between 1 and subsamples (3)" in r.stderr
    assert "Traceback" not in r.stderr


def test_a_trial_runs_the_motion_sequence_it_names():
    """``sequence`` reaches the adaptive policy: a run from a random walk starts with one, and the record says
    which sequence it ran."""
    r = run_map_trial(MapTrial(0, 3, 1, 0, 2, max_duration=60.0, sequence=("RW", "WF")))
    assert r["sequence"] == ("RW", "WF") and r["phases"][0][0] == "RW"
    assert {b[1] for b in r["barcodes"] if b[0] <= r["phases"][0][2]} == {"RW"}
    from swarm_topo_ros.control.adaptive import AdaptiveParams

    assert MapTrial(0, 3, 1, 0, 2).sequence == AdaptiveParams().sequence


def test_the_bench_refuses_an_unknown_motion(tmp_path):
    from bench_support import BENCH

    cmd = [sys.executable, str(BENCH / "map_study.py"), "--sequence", "NM,XX", "--out", str(tmp_path / "x.json")]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "--sequence: two or more of NM, WF, RW (got NM,XX)" in r.stderr
    assert "Traceback" not in r.stderr


def test_a_trial_can_cap_the_feature_floor():
    """``max_floor`` (s) reaches every interior estimate of the run: no interior barcode's threshold exceeds
    it (wall-following estimates keep the scale-free floor)."""
    r = run_map_trial(MapTrial(0, 3, 1, 0, 2, max_duration=60.0, max_floor=0.5))
    interior = [b for b in r["barcodes"] if b[1] != "WF"]
    assert r["max_floor"] == 0.5 and interior and all(b[4] <= 0.5 for b in interior)
    free = run_map_trial(MapTrial(0, 3, 1, 0, 2, max_duration=60.0, max_floor=None))
    assert any(b[4] > 0.5 for b in free["barcodes"] if b[1] != "WF")  # the cap did something


def test_a_trial_sets_the_shortest_event_stream_window():
    """``window_min`` (s) reaches the event-stream rule: every interior window is at least that long unless it
    starts at its phase's start (the first step, 0.1 s), and the default chooses a shorter one."""
    def run(**kw):
        return run_map_trial(MapTrial(0, 3, 1, 0, 2, max_duration=60.0, sequence=("RW", "WF"), **kw))

    def unclipped_interior(rec):  # interior windows that do not start at their phase's start
        starts = {0.1} | {p[2] for p in rec["phases"]}
        return [b for b in rec["barcodes"] if b[1] != "WF" and min(abs(b[5] - s) for s in starts) >= 0.2]
    r = run(window_min=35.0)
    assert r["window_min"] == 35.0 and unclipped_interior(r)
    assert all(b[0] - b[5] >= 35.0 - 1e-6 for b in unclipped_interior(r))
    assert any(b[0] - b[5] < 35.0 - 1e-6 for b in unclipped_interior(run()))  # the option did something
