"""launch/timing.py: the barcode latency summary of a run (pure, from the monitor's triples)."""
from __future__ import annotations

from swarm_topo_ros.launch.timing import BARCODE_LATENCY_DEFINITION, barcode_latency_summary, format_timing


def test_latency_summary_splits_periodic_and_phase_end_and_names_the_worst_barcode():
    triples = [(10.0, False, 0.2), (20.0, False, 1.4), (40.0, True, 0.5), (30.0, False, 0.1)]
    s = barcode_latency_summary(triples)
    assert (s["median"], s["max"], s["n"]) == (0.35, 1.4, 4)
    assert s["periodic"] == {"median": 0.2, "max": 1.4} and s["phase_end"] == {"median": 0.5, "max": 0.5}
    assert s["max_at"] == {"window_end_s": 20.0, "phase_end": False}
    assert s["definition"] == BARCODE_LATENCY_DEFINITION


def test_latency_summary_of_a_run_without_barcodes():
    s = barcode_latency_summary([])
    assert (s["median"], s["max"], s["n"], s["max_at"]) == (None, None, 0, None)
    assert s["periodic"] == {"median": None, "max": None}


def test_the_launcher_line_says_where_the_max_latency_was():
    line = format_timing({"startup_s": {"total_s": 7.5}, "step_wall_s": 12.0,
                          "barcode_latency_s": barcode_latency_summary([(10.0, False, 0.2), (40.0, True, 0.9)])})
    assert "max 0.90 s at t = 40 s, a phase end (2 barcodes)" in line and line.startswith("start-up 7.50 s")
