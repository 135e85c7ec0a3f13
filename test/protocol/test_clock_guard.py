"""The sim times a controller believes: monotone, and under the emulator's hold never past the phase end."""
import math

from swarm_topo_ros.protocol.clock_guard import BACKWARDS, BEYOND_HOLD, ClockGuard


def test_without_hold_only_a_clock_going_back_is_dropped():
    g = ClockGuard()
    assert all(g.admit(t) for t in (0.0, 0.1, 5.0, 1e6))  # no phase bounds the clock
    assert not g.admit(4.0) and g.dropped == {BACKWARDS: 1, BEYOND_HOLD: 0}
    assert g.t == 1e6 and g.last_drop == (4.0, BACKWARDS)
    assert g.admit(1e6)  # the same stamp again is fine


def test_under_the_hold_a_stamp_past_the_phase_end_is_not_the_emulators():
    g = ClockGuard(hold=True)
    assert g.admit(0.0, limit=0.0)  # before phase 0 the emulator waits at its start
    assert not g.admit(1e6, limit=0.0)
    for t in (0.1, 30.0, 75.0):
        assert g.admit(t, limit=75.0)
    # the foreign-clock probe of issue 22: Clock(sec=1000000) twenty times at t = 30 s
    assert not any(g.admit(1e6, limit=75.0) for _ in range(20))
    assert g.dropped[BEYOND_HOLD] == 21 and g.t == 75.0 and g.n_dropped == 21
    assert g.admit(75.0 + 1e-9, limit=75.0)  # within the tolerance
    assert g.admit(200.0, limit=math.inf)  # after the last phase nothing bounds it
    assert not g.admit(math.nan) and not g.admit(math.inf)
