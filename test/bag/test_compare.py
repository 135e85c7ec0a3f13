"""compare_barcodes (bag/compare.py), pure: identical barcodes match; one changed interval, betti, verdict,
a missing or an extra barcode do not, and the report says which window."""
from __future__ import annotations

import copy

from swarm_topo_ros.bag.compare import barcode_key, compare_barcodes


def _barcode(t1: float, *, phase_end: bool = False, h1=((2.5, 7.0),)) -> dict:
    """A barcode dict as ``barcode_to_dict`` gives it (window in s of sim time, intervals [birth, death])."""
    return {"window": [t1 - 10.0, t1], "phase_end": phase_end, "phase": "I" if phase_end else "",
            "betti": [1, len(h1)], "verdict": "", "barcode": {"h0": [[0.0, float("inf")], [0.0, 1.25]],
                                                            "h1": [list(iv) for iv in h1]}}


def _run() -> list[dict]:
    return [_barcode(10.0), _barcode(20.0), _barcode(20.0, phase_end=True), _barcode(30.0, h1=())]


def test_identical_runs_match():
    a, b = _run(), copy.deepcopy(_run())
    cmp = compare_barcodes(a, b[::-1])  # order does not matter
    assert cmp == {"recorded": 4, "replayed": 4, "identical": 4, "different": [], "missing_in_replay": [],
                   "extra_in_replay": [], "match": True}


def test_one_changed_interval_is_different_and_named():
    b = _run()
    b[1]["barcode"]["h1"][0][1] = 7.000000001  # one death, 1 ns of sim time later
    cmp = compare_barcodes(_run(), b)
    assert not cmp["match"]
    assert cmp["identical"] == 3 and cmp["different"] == [[10.0, 20.0, False]]
    assert cmp["missing_in_replay"] == [] and cmp["extra_in_replay"] == []


def test_a_changed_h0_betti_or_verdict_is_different():
    for change in ("h0", "betti", "verdict"):
        b = _run()
        if change == "h0":
            b[2]["barcode"]["h0"][1][1] = 1.5
        elif change == "betti":
            b[2]["betti"] = [2, 1]
        else:
            b[2]["verdict"] = "inconclusive"
        cmp = compare_barcodes(_run(), b)
        assert cmp["different"] == [[10.0, 20.0, True]] and cmp["identical"] == 3 and not cmp["match"], change


def test_a_phase_end_barcode_is_not_the_periodic_one_of_the_same_window():
    a = _run()
    b = [d for d in _run() if not d["phase_end"]]
    cmp = compare_barcodes(a, b)
    assert cmp["missing_in_replay"] == [[10.0, 20.0, True]] and cmp["identical"] == 3 and not cmp["match"]


def test_missing_and_extra_barcodes_are_listed():
    a = _run()
    b = _run()[1:] + [_barcode(40.0)]
    cmp = compare_barcodes(a, b)
    assert cmp["missing_in_replay"] == [[0.0, 10.0, False]] and cmp["extra_in_replay"] == [[30.0, 40.0, False]]
    assert cmp["recorded"] == 4 and cmp["replayed"] == 4 and cmp["identical"] == 3 and not cmp["match"]


def test_nothing_recorded_is_no_match():
    assert compare_barcodes([], _run())["match"] is False
    assert compare_barcodes([], [])["match"] is False


def test_the_key_ignores_what_may_differ_between_runs():
    """Counts and the phase name are not compared (a replay's tags_received may differ); the intervals are."""
    a = _barcode(10.0)
    b = {**copy.deepcopy(a), "tags_received": 123, "phase": "other"}
    assert barcode_key(a) == barcode_key(b)
    b["barcode"]["h1"] = []
    assert barcode_key(a) != barcode_key(b)
