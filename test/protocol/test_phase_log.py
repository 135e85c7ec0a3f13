"""The phase-closing rule of /controller/phase messages (protocol/phase_log.py)."""
import math

from swarm_topo_ros.protocol.phase_log import PhaseLog


def test_finite_end_closes_at_t_end_when_the_next_phase_comes():
    log = PhaseLog()
    assert log.update(0, "I", "NM", 0.0, 40.0, False, 0.0) is None
    closed = log.update(1, "II", "WF", 40.0, 150.0, False, 40.3)
    assert closed is not None and (closed.name, closed.end) == ("I", 40.0)
    assert [p.name for p in log.phases] == ["I", "II"] and not log.current.closed


def test_open_end_closes_at_the_next_start_or_the_finished_stamp():
    log = PhaseLog()
    log.update(0, "a", "NM", 0.0, math.inf, False, 0.0)
    assert log.update(1, "b", "WF", 25.0, math.inf, False, 25.0).end == 25.0
    closed = log.update(1, "b", "WF", 25.0, math.inf, True, 61.2000000004)
    assert closed.end == 61.2  # the finished message's stamp, rounded to the ns
    assert len(log.phases) == 2 and log.update(1, "b", "WF", 25.0, math.inf, True, 70.0) is None  # closed once


def test_an_update_moves_a_provisional_end_and_does_not_close():
    log = PhaseLog()
    log.update(0, "1", "NM", 0.0, 10.0, False, 0.0)
    assert log.update(0, "1", "NM", 0.0, 20.0, False, 10.0) is None
    assert log.current.t_end == 20.0 and not log.current.closed
    assert log.update(1, "2", "WF", 20.0, 30.0, False, 20.0).end == 20.0


def test_phase_at_gives_a_boundary_to_the_phase_that_ends_there():
    log = PhaseLog()
    assert log.phase_at(5.0) is None
    log.update(0, "I", "NM", 0.0, 40.0, False, 0.0)
    log.update(1, "II", "WF", 40.0, 150.0, False, 40.0)
    assert log.phase_at(0.0).name == "I"  # the first phase holds at its own start
    assert log.phase_at(40.0).name == "I"
    assert log.phase_at(40.1).name == "II"


def test_waiting_for_phase_past_the_open_phase_end():
    log = PhaseLog()
    assert not log.waiting_for_phase(10.0)
    log.update(0, "1", "NM", 0.0, 10.0, False, 0.0)
    assert not log.waiting_for_phase(10.0) and log.waiting_for_phase(20.0)
    log.update(0, "1", "NM", 0.0, 10.0, True, 10.0)
    assert not log.waiting_for_phase(20.0)  # closed: nothing more will come
