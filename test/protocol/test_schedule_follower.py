"""The schedule controller's rule (protocol/schedule_follower.py)."""
import pytest

from swarm_topo_ros.defaults import TABLE_II_PHASES
from swarm_topo_ros.protocol.schedule_follower import FINISH, SWITCH, WAIT, ScheduleFollower, Step


def test_switch_at_each_end_and_finish_after_the_last():
    f = ScheduleFollower(TABLE_II_PHASES, 1e-6)
    assert f.step(39.9, 0) == Step(WAIT)
    assert f.step(40.0, 0) == Step(SWITCH, 1)
    assert f.step(299.9999999, 2) == Step(SWITCH, 3)  # within the tolerance
    assert f.step(400.0, 3) == Step(FINISH)


def test_a_clock_jump_skips_phases_and_names_them():
    f = ScheduleFollower(TABLE_II_PHASES, 1e-6)
    step = f.step(200.0, 0)
    assert step.kind == SWITCH and step.index == 2 and step.skipped == ("II",)


def test_an_empty_schedule_is_refused():
    with pytest.raises(ValueError):
        ScheduleFollower((), 1e-6)
