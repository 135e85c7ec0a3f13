"""Which barcode windows are due, and which events may go (protocol/barcode_schedule.py)."""
import dataclasses

import numpy as np
import pytest

from swarm_topo_ros.defaults import TOPOLOGY
from swarm_topo_ros.protocol.barcode_schedule import (
    BarcodeJob,
    BarcodeScheduler,
    job_params,
    periodic_window_start,
    phase_start_at,
    same_estimate,
)

W40 = dataclasses.replace(TOPOLOGY, window=40.0, confirm_previous_window=True)


def test_periodic_window_start_stays_in_its_phase_and_after_zero():
    starts = [0.0, 40.0, 150.0]
    assert periodic_window_start(10.0, 40.0, starts) == 0.0  # never before t = 0
    assert periodic_window_start(40.0, 40.0, starts) == 0.0  # the boundary belongs to the phase that ends there
    assert periodic_window_start(50.0, 40.0, starts) == 40.0  # not back into phase I
    assert periodic_window_start(100.0, 40.0, starts) == 60.0
    assert periodic_window_start(160.0, None, starts) == 150.0
    assert periodic_window_start(30.0, 10.0, []) == 20.0
    assert phase_start_at(150.0, starts) == 40.0 and phase_start_at(150.1, starts) == 150.0


def table_ii(s: BarcodeScheduler, upto: int) -> None:
    phases = [("I", "NM", 0.0, 40.0), ("II", "WF", 40.0, 150.0), ("III", "RW", 150.0, 300.0)]
    for k, (name, motion, t0, t1) in enumerate(phases[:upto]):
        s.on_phase(k, name, motion, t0, t1, False, t0)


def test_periodic_jobs_wait_for_the_phase_their_time_belongs_to():
    s = BarcodeScheduler(10.0, W40)
    table_ii(s, 1)
    jobs = s.due(60.0)
    assert [j.t_end for j in jobs] == [10.0, 20.0, 30.0, 40.0]  # 50 s lies past phase I: not known yet
    assert all(j.phase == "I" and j.t_min == 0.0 for j in jobs)
    assert s.due(60.0) == []
    job = s.on_phase(1, "II", "WF", 40.0, 150.0, False, 40.0)
    assert job == BarcodeJob(40.0, 0.0, "I", "NM", True, 0.0)
    jobs = s.due(60.0)
    # the phase-end barcode of I (window end 40 s), then the periodic ones of II
    assert [(j.t_end, j.phase_end, j.phase) for j in jobs] == [(40.0, True, "I"), (50.0, False, "II"),
                                                               (60.0, False, "II")]
    assert jobs[1].t0 == 40.0 and jobs[2].t0 == 40.0 and jobs[2].t_min == 40.0


def test_with_a_controller_expected_no_periodic_job_comes_before_its_first_phase():
    free = BarcodeScheduler(10.0, W40)  # no controller: barcodes without a phase, at once
    assert [(j.t_end, j.phase) for j in free.due(20.0)] == [(10.0, ""), (20.0, "")]
    s = BarcodeScheduler(10.0, W40, expect_phases=True)
    assert s.due(20.0) == [] and s.next_periodic == 10.0  # tags confirmed before the phase message came
    assert s.waiting_for_first_phase and not free.waiting_for_first_phase
    table_ii(s, 1)
    assert not s.waiting_for_first_phase
    jobs = s.due(20.0)
    assert [(j.t_end, j.phase, j.motion) for j in jobs] == [(10.0, "I", "NM"), (20.0, "I", "NM")]


def test_a_phase_end_at_a_periodic_time_has_the_periodic_estimate():
    """Phase I ends at 40 s, a periodic barcode's time: its phase-end job has the periodic job's window (the base
    station computes it once); the next periodic job, or another motion, does not."""
    s = BarcodeScheduler(10.0, W40)
    table_ii(s, 1)
    periodic = s.due(60.0)[-1]
    s.on_phase(1, "II", "WF", 40.0, 150.0, False, 40.0)
    end, after, _ = s.due(60.0)
    assert (periodic.t_end, periodic.phase_end, end.t_end, end.phase_end) == (40.0, False, 40.0, True)
    assert same_estimate(periodic, end) and same_estimate(end, periodic)
    assert not same_estimate(end, after)
    assert not same_estimate(periodic, dataclasses.replace(end, motion="RW"))
    assert not same_estimate(periodic, dataclasses.replace(end, t0=10.0))


def test_a_phase_end_job_waits_for_its_end_to_be_confirmed():
    s = BarcodeScheduler(10.0, W40)
    table_ii(s, 2)
    s.on_phase(1, "II", "WF", 40.0, 150.0, True, 150.0)  # finished at its t_end
    assert [j.phase for j in s.due(149.9) if j.phase_end] == ["I"]  # not II yet
    jobs = s.due(150.0)
    assert jobs[-1] == BarcodeJob(150.0, 110.0, "II", "WF", True, 40.0)


def test_keep_from_covers_the_confirming_window_and_pending_jobs():
    s = BarcodeScheduler(10.0, W40)
    table_ii(s, 2)
    s.due(100.0)  # releases phase I's end job and the periodic ones up to 100 s
    # the next periodic window [70, 110] and its confirming window [30, 70]: keep from 30 (the open phase II
    # ends at 150 and needs only [70, 150])
    assert s.keep_from(100.0) == pytest.approx(min(110.0 - 80.0, 150.0 - 80.0) - 1e-6)
    assert BarcodeScheduler(10.0, dataclasses.replace(W40, window=None)).keep_from(100.0) is None


def test_job_params_set_the_window_length():
    job = BarcodeJob(50.0, 40.0, "II", "WF", False, 40.0)
    assert job_params(job, W40).window == 10.0
    with pytest.raises(ValueError):
        BarcodeScheduler(0.0, W40)


def test_an_estimate_over_unaccounted_tags_is_undetermined_and_says_why():
    from swarm_topo_ros.protocol.barcode_schedule import unaccounted
    from swarm_topo_ros.topology.estimate_record import TopologyEstimate
    from swarm_topo_ros.topology.persistence import Barcode
    from swarm_topo_ros.topology.significance import REASON_UNACCOUNTED

    est = TopologyEstimate(betti=(1, 1), barcode=Barcode.empty(), threshold=0.0, filtration_end=0.0,
                           window=(0.0, 10.0), n_events_window=0, n_events_used=0, n_landmarks=0, nu=1,
                           landmark_index=np.zeros(0, np.int64), landmark_distances=np.zeros((0, 0)),
                           edges=np.zeros((0, 0)), covering_radius=0.0, confidence=0.9)
    bad = unaccounted(est)
    assert bad.verdict == "undetermined" and bad.confidence == 0.49 and bad.reasons == [REASON_UNACCOUNTED]
    assert bad.betti == est.betti and est.verdict == "confident"  # the original is untouched
    assert unaccounted(bad).reasons == [REASON_UNACCOUNTED]
