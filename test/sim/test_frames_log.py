"""Ground-truth frames in memory or in a file: the same frames back, in time order, one per time."""
from __future__ import annotations

import numpy as np
import pytest

from swarm_topo_ros.sim.frames_log import FramesLog


@pytest.mark.parametrize("in_file", [False, True])
def test_frames_come_back_in_time_order_one_per_time(tmp_path, in_file):
    log = FramesLog(tmp_path / "f.f64" if in_file else None)
    t0, f0 = log.frames(n_agents=3)
    assert t0.shape == (0,) and f0.shape == (0, 3, 2)
    rng = np.random.default_rng(0)
    frames = {t: rng.uniform(0, 1000, (3, 2)) for t in (2.0, 0.0, 1.0)}
    for t, xy in frames.items():
        log.add(t, xy)
    newer = rng.uniform(0, 1000, (3, 2))
    log.add(1.0, newer)  # the same time again: the newer copy is kept
    times, got = log.frames()
    np.testing.assert_array_equal(times, [0.0, 1.0, 2.0])
    np.testing.assert_array_equal(got, np.stack([frames[0.0], newer, frames[2.0]]))
    assert log.n_frames == 4
    with pytest.raises(ValueError, match="a frame of 4 agents"):
        log.add(3.0, np.zeros((4, 2)))
    if in_file:  # on disk, not in memory: 3 agents x 2 + 1 float64 per frame
        assert (tmp_path / "f.f64").stat().st_size == 4 * 7 * 8
