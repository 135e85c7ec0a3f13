"""The resolution datasheet (study/resolution.py): the room, one trial, the sheet and the rule."""
from __future__ import annotations

import math

import numpy as np
import pytest

from swarm_topo_ros.study.resolution import (
    Trial,
    hole_room,
    reference_density,
    reference_threshold,
    resolved_diameter,
    run_trial,
    sheet,
    stated_check,
)
from swarm_topo_ros.study.stats import wilson_interval


def test_the_room_has_one_centred_round_hole_of_the_asked_diameter():
    room = hole_room(300.0)
    assert room.truth_interior() == (1, 1)
    assert room.geometry.area == pytest.approx(800.0**2 - math.pi * 150.0**2, rel=1e-3)
    assert hole_room(0.0).truth_interior() == (1, 0)
    with pytest.raises(ValueError, match="does not fit"):
        hole_room(700.0)


def test_one_trial_is_a_real_simulation_and_estimate():
    r = run_trial(Trial(d=250.0, density_factor=1.0, seed=3, t_end=30.0))
    assert r["agents"] == round(reference_density() * hole_room(250.0).geometry.area)
    assert r["detected"] == (r["betti"] == [1, 1]) and r["false_alarm"] is None
    assert r["seen"] == (r["betti"][0] == 1 and r["betti"][1] >= 1)
    assert r["verdict"] in ("confident", "undetermined")
    none = run_trial(Trial(d=0.0, density_factor=0.5, seed=3, t_end=20.0))
    assert none["detected"] is None and none["false_alarm"] == (none["betti"][1] >= 1)


def _rec(d, k, n, f=1.0):
    return [{"d": d, "density_factor": f, "agents": 100, "seen": i < k, "detected": i < k, "false_alarm": None,
             "confident": True, "betti": [1, 1] if i < k else [1, 0]} for i in range(n)]


def test_sheet_cells_and_the_rule_take_the_smallest_diameter_from_which_on_all_pass():
    recs = _rec(100.0, 10, 40) + _rec(200.0, 40, 40) + _rec(250.0, 39, 40) + _rec(300.0, 40, 40)
    recs += [{"d": 0.0, "density_factor": 1.0, "agents": 100, "detected": None, "false_alarm": i < 2,
              "confident": i < 1} for i in range(40)]
    rows = sheet(recs)
    by = {r["d"]: r for r in rows}
    assert (by[250.0]["detected"]["k"], by[250.0]["detected"]["lo"]) == (39, pytest.approx(wilson_interval(39, 40)[0]))
    assert by[0.0]["false_alarm"]["k"] == 2 and by[0.0]["false_alarm_confident"]["k"] == 1
    assert resolved_diameter(rows) == 200.0  # 39/40 has a lower bound of 0.87 >= 0.85
    assert resolved_diameter(rows, floor=0.9) == 300.0
    assert resolved_diameter(sheet(_rec(400.0, 30, 40))) is None
    # seen (b0 = 1, b1 >= 1) and detected (exactly (1, 1)) are separate columns with their own rule
    extra = [{**r, "detected": False} for r in _rec(200.0, 40, 40)]
    rows = sheet(extra + _rec(300.0, 40, 40))
    assert resolved_diameter(rows) == 200.0 and resolved_diameter(rows, key="detected") == 300.0


def test_the_stated_resolution_is_calibrated_on_the_reference_room_and_splits_the_trials():
    recs = [{"d": d, "density_factor": 1.0, "side": 800.0, "threshold": t, "agents": 600, "seen": True,
             "detected": True, "confident": True, "betti": [1, 1], "resolution_mm": 200.0}
            for d in (100.0, 200.0, 300.0) for t in (3.0, 3.5, 4.0, 4.5)]
    # only the trials with holes the sheet resolved (>= 200 mm) calibrate: quantile of 3.0..4.5 twice
    assert reference_threshold(recs, 200.0) == pytest.approx(float(np.quantile([3.0, 3.5, 4.0, 4.5] * 2, 0.95)))
    big = [{"d": 250.0, "density_factor": 1.0, "side": 2000.0, "threshold": 8.0, "agents": 4000, "seen": False,
            "detected": False, "confident": True, "betti": [1, 0], "resolution_mm": 380.0},
           {"d": 500.0, "density_factor": 1.0, "side": 2000.0, "threshold": 8.0, "agents": 4000, "seen": True,
            "detected": True, "confident": True, "betti": [1, 1], "resolution_mm": 380.0}]
    # the calibration is the reference room's: a 2 m room's larger thresholds do not move it
    assert reference_threshold(recs + big, 200.0) == reference_threshold(recs, 200.0)
    with pytest.raises(ValueError, match="no trial in a 800 mm room at density x2"):
        reference_threshold(recs, 200.0, density_factor=2.0)
    c = stated_check(recs + big)
    assert c["below"]["n"] == 4 + 1 and c["at_or_above"]["n"] == 8 + 1 and c["product"]["n"] == 8 + 2
    assert c["product"]["right_given_confident"]["k"] == 9  # the confident miss of the 250 mm hole
    assert c["at_or_above"]["right_given_confident"]["k"] == 9 == c["at_or_above"]["right_given_confident"]["n"]
    rows = sheet(big)
    assert [(r["side"], r["d"]) for r in rows] == [(2000.0, 250.0), (2000.0, 500.0)]
    assert rows[0]["confident_miss"]["k"] == 1 and rows[0]["resolution_median"] == 380.0
    # one trial a cell: a Wilson lower bound of 0.21; the default side (800 mm) has no row here
    assert resolved_diameter(rows, side=2000.0, floor=0.2) == 500.0 and resolved_diameter(rows, floor=0.2) is None
