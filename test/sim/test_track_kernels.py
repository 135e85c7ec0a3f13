"""The compiled track loops against the numpy expressions they replaced (kept here as the definitions)."""
import numpy as np
import pytest

from swarm_topo_ros.sim.arena import builtin_arena
from swarm_topo_ros.sim.track import EPS_U, Track


def locate_ref(tr: Track, ring, s):
    g = tr.ring_offset[ring] + np.mod(s, tr.ring_length[ring])
    k = np.clip(np.searchsorted(tr.gstart, g, side="right") - 1, 0, tr.gstart.size - 1)
    bad = tr.ring[k] != ring
    k[bad] = np.searchsorted(tr.ring, ring[bad], side="right") - 1
    tan = tr.vec[k] / tr.length[k, None]
    return tr.start[k] + tan * np.clip(g - tr.gstart[k], 0.0, tr.length[k])[:, None], tan


def first_hit_ref(tr: Track, p0, p1):
    rx, ry = (p1[:, 0] - p0[:, 0])[:, None], (p1[:, 1] - p0[:, 1])[:, None]
    sx, sy = tr.vec[None, :, 0], tr.vec[None, :, 1]
    qx, qy = tr.start[None, :, 0] - p0[:, 0, None], tr.start[None, :, 1] - p0[:, 1, None]
    denom = rx * sy - ry * sx
    with np.errstate(divide="ignore", invalid="ignore"):
        u = (qx * sy - qy * sx) / denom
        v = (qx * ry - qy * rx) / denom
    ok = (denom != 0) & (u > EPS_U) & (u <= 1.0) & (v >= 0.0) & (v <= 1.0)
    u = np.where(ok, u, np.inf)
    seg = np.argmin(u, axis=1)
    rows = np.arange(len(p0))
    hit = np.isfinite(u[rows, seg])
    along = tr.s0[seg] + np.where(hit, v[rows, seg], 0.0) * tr.length[seg]
    return hit, np.where(hit, seg, -1), along


def nearest_ref(tr: Track, pos):
    d = pos[:, None, :] - tr.start[None, :, :]
    u = np.clip((d * tr.vec[None]).sum(-1) / (tr.length[None] ** 2), 0.0, 1.0)
    foot = tr.start[None] + u[..., None] * tr.vec[None]
    seg = np.argmin(np.hypot(*(pos[:, None, :] - foot).transpose(2, 0, 1)), axis=1)
    return tr.ring[seg], tr.s0[seg] + u[np.arange(len(pos)), seg] * tr.length[seg]


@pytest.mark.parametrize("name", ["d1", "d2", "d3"])
def test_track_loops_are_the_numpy_definitions(name):
    tr = Track.from_arena(builtin_arena(name), 10.0)
    rng = np.random.default_rng(3)
    ring = rng.integers(0, tr.n_rings, 500)
    s = rng.uniform(-3, 3, 500) * tr.ring_length[ring]  # negative and several laps: wrapped
    s[:5] = tr.ring_length[ring[:5]]  # exactly one lap
    for got, ref in zip(tr.locate(ring, s), locate_ref(tr, ring, s)):
        assert np.array_equal(got, ref)
    x0, y0, x1, y1 = tr.region.bounds
    p0 = np.column_stack([rng.uniform(x0 - 50, x1 + 50, 500), rng.uniform(y0 - 50, y1 + 50, 500)])
    p1 = p0 + rng.normal(0, 200, (500, 2))
    p1[:3] = p0[:3]  # zero-length legs
    for got, ref in zip(tr.first_hit(p0, p1), first_hit_ref(tr, p0, p1)):
        assert np.array_equal(got, ref)
    assert first_hit_ref(tr, p0, p1)[0].sum() > 50  # the legs do cross the track
    for got, ref in zip(tr.nearest(p1), nearest_ref(tr, p1)):
        assert np.array_equal(got, ref)
