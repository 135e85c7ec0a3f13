"""Barcode latency in bounded memory (pure): taken on arrival, pending until the status, forgotten counted."""
from __future__ import annotations

import pytest

from swarm_topo_ros.protocol.barcode_latency import BarcodeLatency


def test_latency_is_from_the_first_status_at_or_after_the_window_end():
    lat = BarcodeLatency(kept=100)
    for k in range(1, 101):  # statuses every 0.1 s of sim time, one per 10 wall ms
        lat.status(k / 10, 1000.0 + k * 0.01)
    lat.status(5.0, 9999.0)  # an old stamp again: ignored
    lat.barcode(10.0, True, 1001.5)
    lat.barcode(5.0, False, 1001.2)
    assert lat.latencies == [(10.0, True, pytest.approx(0.5)), (5.0, False, pytest.approx(0.7))]
    assert lat.statuses == 100 and lat.unknown == 0


def test_a_barcode_before_its_status_waits_for_it_and_a_forgotten_status_is_counted():
    lat = BarcodeLatency(kept=10)
    lat.status(1.0, 0.0)
    lat.barcode(2.0, False, 5.0)  # its window end's status has not arrived yet
    assert lat.latencies == []
    lat.status(1.5, 1.0)
    assert lat.latencies == []
    lat.status(2.0, 4.0)
    assert lat.latencies == [(2.0, False, 1.0)]
    lat.barcode(2.5, False, 6.0)  # the monitor's copy of status 2.5 comes after the barcode: latency 0, not < 0
    lat.status(2.5, 6.004)
    assert lat.latencies[-1] == (2.5, False, 0.0)
    for k in range(30):  # the deque keeps the last 10 of these
        lat.status(3.0 + k, 10.0 + k)
    lat.barcode(4.0, False, 50.0)  # status 4.0 was forgotten: not a wrong number, counted as unknown
    lat.barcode(30.0, False, 50.0)  # kept
    assert lat.unknown == 1 and lat.latencies[-1] == (30.0, False, 13.0)
    with pytest.raises(ValueError):
        BarcodeLatency(kept=0)
