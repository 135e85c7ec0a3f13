"""``launch/summary.py``: what ``summary.json`` holds for given monitor data (pure: a fake monitor, no DDS)."""
from __future__ import annotations

import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from swarm_topo_ros.jsonio import write_json
from swarm_topo_ros.launch.options import LaunchOptions
from swarm_topo_ros.launch.scenario import resolve_scenario
from swarm_topo_ros.launch.summary import build_summary, phase_table, phases_ran, tag_accounting


def barcode_record(betti=(1, 0), window=(250.0, 300.0), verdict="confident", confidence=0.9) -> dict:
    """A phase-end barcode as ``RunMonitorNode.phase_record`` gives it (``nodes/convert.barcode_to_dict``)."""
    return {"window": list(window), "n_events_window": 4000, "n_events": 3000, "n_landmarks": 100,
            "persistence_threshold": 0.5, "filtration_end": 6.0, "betti": list(betti), "verdict": verdict,
            "confidence": confidence, "reasons": ["r1"],
            "barcode": {"h0": [[0.0, "inf"]], "h1": [[1.0, 5.0], [2.0, 2.5]]}}


class FakeMonitor:
    """The part of ``RunMonitorNode`` that ``build_summary`` reads."""

    def __init__(self, records=None, *, sim_time=300.0, published=1000, received=1000, admitted=1000, excess=0,
                 rejected=None, phases=None, phase_end=None, finished=None, truth=None, periodic=None):
        self.records = records or {}
        self.sim_time = sim_time
        self.tags_published, self.tags_received = published, received
        self.tags_admitted, self.tags_excess = admitted, excess
        self.tags_rejected = dict(rejected or {})
        self.phases = phases or {}
        self.phase_end = phase_end if phase_end is not None else {k: None for k in self.records}
        self.finished = finished
        self.n_barcodes = 31
        self.periodic = periodic or {}
        self._truth = truth

    def phase_record(self, name):
        return self.records.get(name)

    def ground_truth(self):
        if self._truth is None:
            return np.zeros(0), np.zeros((0, 0, 2))
        return self._truth


def phase_msg(index, name, motion, t_start, t_end, n_switched=150, n_failed=0):
    return SimpleNamespace(index=index, name=name, motion=motion, t_start=t_start, t_end=t_end,
                           n_switched=n_switched, n_failed=n_failed)


def summary_of(mon, *, scenario="case1", wall=100.0, step=80.0, status="complete", problems=(), timing=None,
               **opt_over):
    opt = LaunchOptions(out=Path("run"), scenario=scenario, **opt_over)
    return build_summary(opt, resolve_scenario(opt), mon, wall_time=wall, step_wall=step, status=status,
                         problems=list(problems), domain_id=7, max_lead=15.0, timing=timing)


def test_a_complete_case_gives_the_documented_fields():
    mon = FakeMonitor({"case1": barcode_record()}, phases={0: phase_msg(0, "case1", "NM", 0.0, 300.0, 148, 2)})
    s = summary_of(mon, seed=3, timing={"startup_s": {"total_s": 1.5}, "step_wall_s": 79.0})
    assert s["status"] == "complete" and s["problems"] == []
    assert (s["scenario"], s["arena"], s["agents"], s["seed"], s["duration_s"]) == ("case1", "d1", 150, 3, 300.0)
    assert s["controller"] == "schedule" and s["adaptive"] is None
    assert s["parameters"]["domain_id"] == 7 and s["parameters"]["max_lead_s"] == 15.0
    assert s["parameters"]["record"] is None and s["parameters"]["schedule_file"] is None
    (ph,) = s["phases"]
    assert (ph["name"], ph["motion"], ph["t_start"], ph["t_end"]) == ("case1", "NM", 0.0, 300.0)
    assert ph["betti"] == [1, 0] and ph["truth"] == [1, 0] and ph["paper"] == [1, 0]
    assert (ph["verdict"], ph["confidence"], ph["reasons"]) == ("confident", 0.9, ["r1"])
    assert (ph["n_events"], ph["n_events_used"], ph["n_landmarks"]) == (4000, 3000, 100)
    assert ph["window"] == [250.0, 300.0] and ph["filtration_end"] == 6.0 and ph["persistence_threshold"] == 0.5
    assert ph["intervals"] == [[0, 0.0, "inf"], [1, 1.0, 5.0], [1, 2.0, 2.5]]
    assert (ph["n_switched"], ph["n_failed"]) == (148, 2)
    # no ground-truth samples: nothing to judge the explored region by
    assert ph["explored_truth"] is None and ph["correct"] is None and s["map"]["explored_truth"] is None
    # the map from the phase's Betti numbers, judged against the arena's
    assert s["map"]["correct"] is True and s["map"]["truth"]["holes"] == [0, 0] and s["map"]["holes"] == 0
    assert (s["tags_published"], s["tags_received"], s["n_barcodes"]) == (1000, 1000, 31)
    assert s["tags_received_exceeds_published"] is False and s["tags_excess"] == 0
    assert s["wall_time_s"] == 100.0 and s["stepping_wall_time_s"] == 80.0 and s["sim_time_s"] == 300.0
    assert s["realtime_factor"] == pytest.approx(3.0) and s["realtime_factor_stepping"] == pytest.approx(3.75)
    assert s["startup_s"] == {"total_s": 1.5} and s["step_wall_s"] == 79.0


def test_the_summary_is_strict_json(tmp_path):
    s = summary_of(FakeMonitor({"case1": barcode_record()}))
    write_json(tmp_path / "summary.json", s)
    back = json.loads((tmp_path / "summary.json").read_text())  # "inf" bars as strings, no NaN/Infinity
    assert back["phases"][0]["intervals"][0] == [0, 0.0, "inf"] and back["status"] == "complete"


def test_a_wrong_estimate_is_reported_against_the_truth():
    s = summary_of(FakeMonitor({"case1": barcode_record(betti=(1, 2))}))
    assert s["phases"][0]["betti"] == [1, 2] and s["phases"][0]["truth"] == [1, 0]
    assert s["map"]["correct"] is False


def test_a_growing_wall_trace_reaches_the_map_as_a_lower_bound():
    """Table II: NM (1, 0), WF (1, 1), RW (1, 1), then a WF (2, 2) whose confirming window closed one circle."""
    recs = {"I": barcode_record((1, 0), (50.0, 100.0)), "II": barcode_record((1, 1), (200.0, 250.0)),
            "III": barcode_record((1, 1), (250.0, 300.0)), "IV": barcode_record((2, 2), (350.0, 400.0))}
    for name, r in recs.items():
        r["previous_betti"] = [1, 1] if name == "IV" else list(r["betti"])
    s = summary_of(FakeMonitor(recs, sim_time=400.0), scenario="switching")
    assert [p["previous_betti"] for p in s["phases"]] == [[1, 0], [1, 1], [1, 1], [1, 1]]
    assert "at least (the trace was still growing)" in s["map"]["text"] and s["map"]["consistent"] is None
    # a barcode without the field (a bag recorded before it) reads as "not known": a count, as before
    del recs["IV"]["previous_betti"]
    s = summary_of(FakeMonitor(recs, sim_time=400.0), scenario="switching")
    assert s["phases"][3]["previous_betti"] is None and s["map"]["consistent"] is True


def test_the_periodic_barcodes_that_split_the_free_space_reach_the_map_as_passage_evidence():
    recs = {"I": barcode_record((1, 0), (50.0, 100.0)), "II": barcode_record((1, 1), (200.0, 250.0)),
            "III": barcode_record((1, 1), (250.0, 300.0)), "IV": barcode_record((2, 2), (350.0, 400.0))}
    s = summary_of(FakeMonitor(recs, sim_time=400.0, periodic={"I": [10, 0], "III": [10, 3]}), scenario="switching")
    assert [(p["n_periodic"], p["n_split"]) for p in s["phases"]] == [(10, 0), (0, 0), (10, 3), (0, 0)]
    assert s["map"]["passages"] == 1 and s["map"]["claims_right"] is None  # no ground truth to judge by
    assert s["map"]["correct"] is True and "narrow passages: at least one (3 of 10" in s["map"]["text"]
    s = summary_of(FakeMonitor(recs, sim_time=400.0, periodic={"III": [10, 1]}), scenario="switching")
    assert s["map"]["passages"] is None and "narrow passages: not determined" in s["map"]["text"]


def test_a_phase_without_barcode_has_no_results_and_stays_out_of_the_map():
    mon = FakeMonitor({"I": barcode_record(window=(0.0, 50.0))}, sim_time=60.0)
    s = summary_of(mon, scenario="switching", status="timeout", problems=["wall timeout"])
    assert [p["name"] for p in s["phases"]] == ["I", "II", "III", "IV"]
    assert s["phases"][0]["betti"] == [1, 0]
    for p in s["phases"][1:]:
        assert p["betti"] is None and p["verdict"] is None and p["intervals"] == [] and p["n_events"] is None
        assert p["n_switched"] is None and p["truth"] is not None
    assert [p["paper"] is not None for p in s["phases"]] == [True] * 4
    assert s["status"] == "timeout" and s["problems"] == ["wall timeout"]


def test_no_monitor_gives_none_not_zero():
    s = summary_of(None, status="child died", step=None)
    assert s["tags_published"] is None and s["tags_received"] is None and s["n_barcodes"] is None
    assert s["tags_rejected"] is None and s["tags_received_exceeds_published"] is None
    assert s["sim_time_s"] == 0.0 and s["realtime_factor"] == 0.0 and s["realtime_factor_stepping"] is None
    assert s["phases"][0]["betti"] is None and s["map"]["correct"] is False


def test_no_wall_time_gives_no_realtime_factor():
    assert summary_of(FakeMonitor(), wall=0.0, step=None)["realtime_factor"] is None


def test_more_tags_received_than_published_is_flagged_with_the_refusals_by_reason():
    mon = FakeMonitor({"case1": barcode_record()}, published=1000, received=1012,
                      rejected={"duplicate": 8, "unknown agent": 4, "self encounter": 0})
    s = summary_of(mon)
    assert s["tags_received_exceeds_published"] is True
    assert s["tags_rejected"] == {"duplicate": 8, "unknown agent": 4, "self encounter": 0}
    (problem,) = s["problems"]
    assert "tags_received 1012 > tags_published 1000" in problem and "12 tags did not come" in problem
    # by reason, the reasons with no tag left out
    assert "refused by reason: duplicate 8, unknown agent 4" in problem and "self encounter" not in problem


def test_equal_counts_are_not_flagged_and_the_launcher_problems_come_first():
    s = summary_of(FakeMonitor({"case1": barcode_record()}, published=500, received=500), problems=["a"])
    assert s["tags_received_exceeds_published"] is False and s["problems"] == ["a"]


def test_admitted_tags_beyond_the_published_ones_are_a_problem():
    tags, problems = tag_accounting(FakeMonitor(published=100, received=100, admitted=104, excess=4))
    assert tags == {"tags_admitted": 104, "tags_excess": 4, "tags_rejected": {},
                    "tags_received_exceeds_published": False}
    assert len(problems) == 1 and problems[0].startswith("4 admitted tags beyond tags_published")


def test_tags_rejected_is_a_copy_of_the_monitor_counts():
    mon = FakeMonitor(rejected={"duplicate": 1})
    tags, _ = tag_accounting(mon)
    mon.tags_rejected["duplicate"] = 99
    assert tags["tags_rejected"] == {"duplicate": 1}


def test_explored_truth_from_ground_truth_samples():
    """Agents on a 30 mm grid over d1 (swept discs of 25 mm overlap) in the barcode's window: explored (1, 0)."""
    import shapely

    from swarm_topo_ros.sim.arena import builtin_arena

    arena = builtin_arena("d1")
    minx, miny, maxx, maxy = arena.geometry.bounds
    pts = [(x, y) for x in np.arange(minx, maxx, 30.0) for y in np.arange(miny, maxy, 30.0)
           if arena.geometry.contains(shapely.Point(x, y))]
    times = np.arange(250.0, 301.0, 1.0)
    frames = np.stack([np.asarray(pts)] * len(times))
    s = summary_of(FakeMonitor({"case1": barcode_record()}, truth=(times, frames)))
    ph = s["phases"][0]
    assert ph["explored_truth"] == [1, 0] and ph["correct"] is True and ph["explored"] is not None
    assert s["map"]["explored_truth"] is not None and s["map"]["correct_explored"] is True


def test_adaptive_phases_are_those_that_ran():
    """Ended phases from their phase-end barcodes (in window order), then one started but not ended."""
    opt = LaunchOptions(out=Path("run"), controller="adaptive")
    sc = resolve_scenario(opt)
    assert phases_ran(sc, None) == []
    ends = {"2": SimpleNamespace(phase="2", motion="WF", window_end=70.0),
            "1": SimpleNamespace(phase="1", motion="NM", window_end=30.0)}
    mon = FakeMonitor(phase_end=ends, phases={0: phase_msg(0, "1", "NM", 0.0, 30.0),
                                              2: phase_msg(2, "3", "RW", 70.0, 80.0)})
    got = [(p.name, p.motion, p.t_start, p.t_end) for p in phases_ran(sc, mon)]
    assert got == [("1", "NM", 0.0, 30.0), ("2", "WF", 30.0, 70.0), ("3", "RW", 70.0, 80.0)]
    s = build_summary(opt, sc, mon, wall_time=10.0, step_wall=9.0, status="interrupted", problems=[],
                      domain_id=0, max_lead=15.0)
    assert s["controller"] == "adaptive" and s["adaptive"]["sequence"] == ["NM", "WF", "RW", "WF"]
    assert [p["name"] for p in s["phases"]] == ["1", "2", "3"] and all(p["paper"] is None for p in s["phases"])


def test_phase_table_has_a_paper_column_only_when_comparable():
    s = summary_of(FakeMonitor({"case1": barcode_record()}, phases={0: phase_msg(0, "case1", "NM", 0, 300)}))
    table = phase_table(s)
    head, row = table.splitlines()
    assert "paper" in head.split() and row.split()[0] == "case1" and "150/150" in row and "(1, 0)" in row
    s["phases"][0]["paper"] = None
    assert "paper" not in phase_table(s).splitlines()[0].split()
