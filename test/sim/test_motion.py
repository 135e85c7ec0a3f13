"""The cockroach motion model: confinement, wall following, and its distributions."""
import dataclasses
import math

import numpy as np
import pytest
import shapely

from swarm_topo_ros.defaults import MOTION, TAU_EXIT_NM
from swarm_topo_ros.sim.arena import builtin_arena
from swarm_topo_ros.sim.motion import ZONE_C, ZONE_P, Swarm
from swarm_topo_ros.sim.run import simulate


def _dist_to_boundary(arena, pos):
    return shapely.distance(arena.geometry.boundary, shapely.points(pos))


@pytest.mark.parametrize("name, motion", [("d2", "NM"), ("d3", "RW"), ("d2", "WF")])
def test_agents_stay_inside_and_out_of_holes(name, motion):
    arena = builtin_arena(name)
    res = simulate(arena, 120, 60.0, motion, seed=3, record_every=0.1)
    xy = res.frames.reshape(-1, 2)
    assert shapely.contains_xy(arena.geometry, xy[:, 0], xy[:, 1]).all()


def test_wall_followers_stay_in_peripheral_zone_and_circulate():
    arena = builtin_arena("d2")
    params = dataclasses.replace(MOTION, tau_exit=math.inf)
    sw = Swarm(arena, 60, params, seed=5)
    for _ in range(2000):  # 200 s: nearly every agent has reached a wall, and stays there
        sw.step()
    on = sw.zone == ZONE_P
    assert on.mean() > 0.9
    ring0, s_prev = sw.ring.copy(), sw.s.copy()
    travelled = np.zeros(sw.n)
    for _ in range(1200):  # 120 s more
        sw.step()
        assert (sw.zone[on] == ZONE_P).all()
        d = _dist_to_boundary(arena, sw.pos[on])
        assert (d < params.r_p).all()
        assert (sw.ring[on] == ring0[on]).all()
        ds = (sw.s - s_prev) * sw.wdir
        assert (ds[on] >= -1e-9).all()  # never walks backwards
        travelled += ds
        s_prev = sw.s.copy()
    travelled = travelled[on]
    # moving ~92% of the time at 10 mm/s: about 1100 mm in 120 s
    assert np.median(travelled) == pytest.approx(0.917 * 10.0 * 120.0, rel=0.15)
    # both the outer wall and the hole's wall are followed
    assert set(np.unique(sw.ring[on])) == {0, 1}


def test_random_walk_segment_lengths_are_exponential_with_mean_lstar():
    arena = builtin_arena("d1")
    params = dataclasses.replace(MOTION, tau_exit=0.0)
    sw = Swarm(arena, 200, params, seed=1)
    # sample segment lengths as drawn at each turn (exactly consumed within steps)
    lengths = []
    for _ in range(600):
        sw.step()
        new = sw.last.turned & (sw.zone == ZONE_C)
        lengths.append(sw.seg_left[new] + 0.0)  # remaining of the new segment (memoryless)
    arr = np.concatenate(lengths)
    assert arr.size > 2000
    # the remaining part of an exponential segment is exponential with the same mean
    assert arr.mean() == pytest.approx(params.segment_length, rel=0.08)


def test_stop_durations_and_stopped_fraction_match_table_one():
    arena = builtin_arena("d1")
    sw = Swarm(arena, 300, MOTION, seed=2)
    drawn, still_frac = [], []
    for _ in range(4000):  # 400 s
        prev = sw.pos.copy()
        sw.step()
        d = sw.last.stop_drawn
        drawn.append(d[np.isfinite(d)])
        still_frac.append(np.all(sw.pos == prev, axis=1).mean())
    d = np.concatenate(drawn)
    c = MOTION.central
    # about one stop per tau_stop = 20 s of motion per agent
    assert d.size == pytest.approx(300 * 400 / (c.tau_stop + 1.865), rel=0.1)
    mean_stop = c.p_short * c.tau_short + (1 - c.p_short) * c.tau_long  # 1.865 s
    assert d.mean() == pytest.approx(mean_stop, rel=0.15)
    # a mixture of two exponentials: 93 % short (0.5 s) and 7 % long (20 s)
    assert np.mean(d > 5.0) == pytest.approx((1 - c.p_short) * np.exp(-5.0 / c.tau_long), rel=0.25)
    assert np.median(d) == pytest.approx(0.4, abs=0.1)
    # fraction of time standing still = E[stop] / (E[stop] + tau_stop) = 8.5 %
    assert np.mean(still_frac[500:]) == pytest.approx(mean_stop / (mean_stop + c.tau_stop), rel=0.2)


def test_exit_angles_lie_in_open_interval_and_are_uniform():
    arena = builtin_arena("d1")
    sw = Swarm(arena, 200, dataclasses.replace(MOTION, tau_exit=1.0), seed=4)
    angles = []
    for _ in range(2000):
        sw.step()
        a = sw.last.exit_angle[sw.last.exited]
        angles.append(a)
    a = np.concatenate(angles)
    assert a.size > 300
    assert ((a > 0) & (a < np.pi)).all()
    assert a.mean() == pytest.approx(np.pi / 2, rel=0.08)
    hist, _ = np.histogram(a, bins=4, range=(0, np.pi))
    assert hist.min() > 0.75 * hist.mean()


def test_wall_time_before_exit_has_mean_tau_exit():
    arena = builtin_arena("d1")
    sw = Swarm(arena, 200, MOTION, seed=6)  # NM, 7.69 s
    on_since = np.full(sw.n, np.nan)
    durations = []
    for _ in range(4000):
        was = sw.zone == ZONE_P
        sw.step()
        now = sw.zone == ZONE_P
        started = now & ~was
        on_since[started] = sw.t
        left = was & sw.last.exited
        durations.append(sw.t - on_since[left])
        on_since[left] = np.nan
    d = np.concatenate(durations)
    d = d[np.isfinite(d)]
    assert d.size > 300
    # wall time includes stops on the wall (~8.5 % of the time), so the mean
    # exceeds tau_exit by that fraction
    assert d.mean() == pytest.approx(TAU_EXIT_NM / (1 - 0.085), rel=0.15)


def test_rw_agents_leave_the_wall_at_once_and_wf_never():
    arena = builtin_arena("d1")
    rw = Swarm(arena, 100, dataclasses.replace(MOTION, tau_exit=0.0), seed=1)
    on = []
    for _ in range(1000):
        rw.step()
        on.append((rw.zone == ZONE_P).mean())
    assert np.mean(on) < 0.05
    wf = Swarm(arena, 50, dataclasses.replace(MOTION, tau_exit=math.inf), seed=1)
    exits = 0
    for _ in range(2000):
        wf.step()
        exits += wf.last.exited.sum()
    assert exits == 0 and (wf.zone == ZONE_P).mean() > 0.5


def test_set_tau_exit_validates_and_applies_per_agent():
    sw = Swarm(builtin_arena("d1"), 10, dataclasses.replace(MOTION, tau_exit=math.inf), seed=0)
    for bad in (float("nan"), -1.0, "fast", None, True):
        with pytest.raises(ValueError):
            sw.set_tau_exit(3, bad)
    assert math.isinf(sw.tau_exit[3])
    sw.set_tau_exit(3, 0.0)
    assert sw.tau_exit[3] == 0.0 and np.isinf(np.delete(sw.tau_exit, 3)).all()


def test_same_seed_same_trajectories_different_seed_different():
    a = builtin_arena("d3")
    r1 = simulate(a, 80, 20.0, "NM", seed=11, record_every=1.0)
    r2 = simulate(a, 80, 20.0, "NM", seed=11, record_every=1.0)
    r3 = simulate(a, 80, 20.0, "NM", seed=12, record_every=1.0)
    assert np.array_equal(r1.frames, r2.frames)
    assert np.array_equal(r1.events.t, r2.events.t) and np.array_equal(r1.events.a, r2.events.a)
    assert not np.array_equal(r1.frames, r3.frames)


def test_cluster_start_is_compact_and_uniform_start_is_spread():
    from swarm_topo_ros.defaults import INIT
    a = builtin_arena("d1")
    c = Swarm(a, 150, seed=0)
    assert np.hypot(*(c.pos - np.array(a.default_start())).T).max() <= INIT.cluster_radius + 1e-6
    u = Swarm(a, 150, init=dataclasses.replace(INIT, mode="uniform"), seed=0)
    assert np.hypot(*(u.pos - u.pos.mean(0)).T).max() > 250
    assert (c.zone == ZONE_C).all()
