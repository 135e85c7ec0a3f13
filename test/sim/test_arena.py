"""Arenas: built-ins, files, validation errors and ground truth from geometry."""
import json

import pytest
from shapely.geometry import Polygon

from swarm_topo_ros.sim.arena import ArenaError, builtin_arena, load_arena, load_arena_file


@pytest.mark.parametrize("name, interior, boundary", [
    ("d1", (1, 0), (1, 1)),
    ("d2", (1, 1), (2, 2)),
    ("d3", (1, 1), (2, 2)),
])
def test_builtin_truth(name, interior, boundary):
    a = builtin_arena(name)
    assert a.truth_interior() == interior
    assert a.truth_boundary() == boundary
    assert a.truth("WF") == boundary and a.truth("NM") == interior and a.truth("RW") == interior


def test_builtin_sizes_are_about_a_metre():
    for name in ("d1", "d2", "d3"):
        x0, y0, x1, y1 = builtin_arena(name).bounds
        assert 499 <= x1 - x0 <= 1500 and 499 <= y1 - y0 <= 1000


def test_geojson_multipolygon_with_holes(tmp_path):
    def sq(x0, s):
        return [[x0, 0], [x0 + s, 0], [x0 + s, s], [x0, s], [x0, 0]]
    hole = [[50, 50], [150, 50], [150, 150], [50, 150], [50, 50]]
    gj = {"type": "Feature", "properties": {}, "geometry": {
        "type": "MultiPolygon", "coordinates": [[sq(0, 200), hole], [sq(400, 200)]]}}
    f = tmp_path / "two.geojson"
    f.write_text(json.dumps(gj))
    a = load_arena(str(f))
    assert a.truth_interior() == (2, 1)
    assert a.truth_boundary() == (3, 3)
    assert a.name == "two"


def test_wkt_file(tmp_path):
    f = tmp_path / "ring.wkt"
    f.write_text("POLYGON ((0 0, 600 0, 600 600, 0 600, 0 0), (200 200, 400 200, 400 400, 200 400, 200 200))")
    assert load_arena_file(f).truth_interior() == (1, 1)


@pytest.mark.parametrize("content, cause", [
    ("POLYGON ((0 0, 100 100, 100 0, 0 100, 0 0))", "invalid polygon"),
    ("POLYGON EMPTY", "empty"),
    ("", "empty"),
    ("not a shape at all", "not valid WKT"),
    ("LINESTRING (0 0, 100 100)", "expected a Polygon"),
    # two 300 mm rooms joined by a 4 mm slit: narrower than an agent
    ("POLYGON ((0 0, 300 0, 300 148, 400 148, 400 0, 700 0, 700 300, 400 300, 400 152, 300 152, 300 300, 0 300, 0 0))",
     "narrower than an agent"),
])
def test_bad_wkt_is_refused_naming_file_and_cause(tmp_path, content, cause):
    f = tmp_path / "bad.wkt"
    f.write_text(content)
    with pytest.raises(ArenaError) as err:
        load_arena_file(f)
    assert str(f) in str(err.value)
    assert cause in str(err.value)


def test_bad_geojson_and_missing_file(tmp_path):
    f = tmp_path / "bad.json"
    f.write_text("{not json")
    with pytest.raises(ArenaError, match="not valid JSON"):
        load_arena_file(f)
    f.write_text(json.dumps({"type": "FeatureCollection", "features": []}))
    with pytest.raises(ArenaError, match="exactly one feature"):
        load_arena_file(f)
    missing = tmp_path / "nope.wkt"
    with pytest.raises(ArenaError, match="cannot read") as err:
        load_arena(str(missing))
    assert str(missing) in str(err.value)


def test_zero_area_refused():
    from swarm_topo_ros.sim.arena import make_arena
    with pytest.raises(ArenaError, match="zero area|invalid"):
        make_arena(Polygon([(0, 0), (100, 0), (200, 0), (0, 0)]), "flat", "inline")
