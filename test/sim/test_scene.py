"""What a viewer draws (sim/scene.py): rings, motion states, encounter midpoints, the arena's GeoJSON."""
from __future__ import annotations

import json

import numpy as np
from shapely.geometry import MultiPolygon, Polygon

from swarm_topo_ros.sim.arena import builtin_arena, load_arena_file, make_arena
from swarm_topo_ros.sim.motion import ZONE_P, Swarm
from swarm_topo_ros.sim.scene import (
    STATE_NAMES,
    STATE_STOPPED,
    STATE_WALK,
    STATE_WALL,
    arena_geojson_text,
    arena_rings,
    encounter_midpoints,
    motion_states,
)


def test_rings_are_the_walls_and_holes_closed_in_mm():
    walls, holes = arena_rings(builtin_arena("d1"))
    assert len(walls) == 1 and holes == []
    walls, holes = arena_rings(builtin_arena("d2"))
    assert len(walls) == 1 and len(holes) == 1
    for ring in walls + holes:
        assert ring.ndim == 2 and ring.shape[1] == 2 and np.array_equal(ring[0], ring[-1])
    # the d2 hole lies inside the outer wall: its extent is smaller (mm)
    assert np.ptp(holes[0][:, 0]) < np.ptp(walls[0][:, 0])
    sq = lambda x0, y0, s: Polygon([(x0, y0), (x0 + s, y0), (x0 + s, y0 + s), (x0, y0 + s)])  # noqa: E731
    two = make_arena(MultiPolygon([sq(0, 0, 300).difference(sq(100, 100, 100)), sq(500, 0, 300)]), "two", "test")
    walls, holes = arena_rings(two)
    assert len(walls) == 2 and len(holes) == 1


def test_motion_states_follow_the_swarm_and_take_no_draw():
    sw = Swarm(builtin_arena("d1"), 60, seed=3)
    seen = set()
    for _ in range(400):
        sw.step()
        before = sw.rng.bit_generator.state
        s = motion_states(sw)
        assert sw.rng.bit_generator.state == before  # reading the state takes no random draw
        assert s.shape == (60,) and s.dtype == np.int8
        np.testing.assert_array_equal(s == STATE_STOPPED, sw.stopped)
        np.testing.assert_array_equal(s == STATE_WALL, (sw.zone == ZONE_P) & ~sw.stopped)
        np.testing.assert_array_equal(s == STATE_WALK, (sw.zone != ZONE_P) & ~sw.stopped)
        seen.update(s.tolist())
    assert seen == {STATE_WALK, STATE_WALL, STATE_STOPPED} and len(STATE_NAMES) == 3


def test_encounter_midpoints():
    pos = np.array([[0.0, 0.0], [10.0, 0.0], [0.0, 20.0]])
    np.testing.assert_allclose(encounter_midpoints(pos, np.array([[0, 1], [0, 2]])), [[5.0, 0.0], [0.0, 10.0]])
    assert encounter_midpoints(pos, np.zeros((0, 2), dtype=np.int64)).shape == (0, 2)


def test_geojson_text_is_what_arena_file_reads(tmp_path):
    for name in ("d1", "d2", "d3"):
        arena = builtin_arena(name)
        text = arena_geojson_text(arena)
        obj = json.loads(text)
        assert obj["type"] == "Feature" and obj["properties"]["units"] == "mm"
        path = tmp_path / f"{name}.geojson"
        path.write_text(text)
        back = load_arena_file(path)
        assert back.geometry.equals(arena.geometry) and back.truth_interior() == arena.truth_interior()
