"""The seeded random arena generator: determinism, the rules every arena keeps, errors, GeoJSON, scenarios."""
import itertools
import json
import time

import numpy as np
import pytest
import shapely
from shapely.geometry import Polygon

from swarm_topo_ros.defaults import ARENA_GENERATOR as GEN
from swarm_topo_ros.defaults import MOTION
from swarm_topo_ros.sim.arena import ArenaError, builtin_arena, load_arena_file
from swarm_topo_ros.sim.arena_generator import arena_to_geojson, generate_arena, generator_options, save_arena_geojson
from swarm_topo_ros.sim.run import simulate

#: (seed, holes, regions): seeds 0..49, every combination of holes 0..3 and regions 1..3 four times or more.
COMBOS = [(s, h, r) for s, (h, r) in zip(range(50), itertools.cycle(itertools.product(range(4), range(1, 4))))]


@pytest.fixture(scope="module")
def arenas():
    return {(s, h, r): generate_arena(s, holes=h, regions=r) for s, h, r in COMBOS}


def _holes(arena):
    return [Polygon(ring) for p in arena.polygons for ring in p.interiors]


def test_same_arguments_same_arena_and_the_source_reproduces_it():
    a, b = generate_arena(7, holes=2), generate_arena(7, holes=2)
    assert a.geometry.equals_exact(b.geometry, 0.0) and a.source == b.source and a.name == "gen-7"
    # the source holds the resolved options: generating from them gives the very same geometry
    free = generate_arena(11)
    opts = generator_options(free.source)
    again = generate_arena(opts["seed"], holes=opts["holes"], regions=opts["regions"], size=opts["size"])
    assert again.geometry.equals_exact(free.geometry, 0.0)


def test_different_seeds_give_different_arenas():
    geoms = [generate_arena(s, holes=1).geometry for s in range(6)]
    for g1, g2 in itertools.combinations(geoms, 2):
        assert g1.symmetric_difference(g2).area > 1e3


def test_every_arena_keeps_the_rules(arenas):
    wall_gap = []
    for (seed, holes, regions), arena in arenas.items():
        g = arena.geometry
        assert g.is_valid and isinstance(g, Polygon), seed
        assert arena.truth_interior() == (1, holes), seed
        tmap = arena.truth_map()
        assert len(tmap["regions"]) == regions and tmap["passages"] == regions - 1, (seed, tmap)
        assert sum(r["holes"] for r in tmap["regions"]) == holes, (seed, tmap)
        x0, y0, x1, y1 = arena.bounds
        opts = generator_options(arena.source)
        assert max(x1 - x0, y1 - y0) == pytest.approx(opts["size"], abs=1e-6)
        assert GEN.size_min <= max(x1 - x0, y1 - y0) <= GEN.size_max
        hs = _holes(arena)
        for h in hs:
            radius = shapely.maximum_inscribed_circle(h, 0.01).length
            assert 2 * radius >= GEN.hole_min_size - 0.05, seed
            wall_gap.append(g.exterior.distance(h))
        for h1, h2 in itertools.combinations(hs, 2):
            assert h1.distance(h2) >= GEN.hole_clearance - 1e-6, seed
        # the wall-following track (wall_offset inside) has one ring per wall: no two walls' tracks merge
        track = g.buffer(-MOTION.wall_offset, join_style="mitre", mitre_limit=10.0)
        assert isinstance(track, Polygon) and len(track.interiors) == holes, seed
    assert min(wall_gap) >= GEN.hole_clearance - 1e-6


def test_passages_are_narrow_and_the_rooms_wide():
    arena = generate_arena(3, holes=0, regions=3)
    g = arena.geometry
    # an opening just below the narrowest passage keeps the arena whole, one just above cuts it in three
    below = g.buffer(-GEN.passage_width_min / 2 + 1).buffer(GEN.passage_width_min / 2 - 1)
    above = g.buffer(-GEN.passage_width_max / 2 - 1).buffer(GEN.passage_width_max / 2 + 1)
    assert isinstance(below, Polygon)
    assert len(above.geoms) == 3


def test_random_options_stay_in_range():
    seen_holes, seen_sizes = set(), []
    for seed in range(12):
        opts = generator_options(generate_arena(seed).source)
        assert opts["regions"] == GEN.default_regions
        assert 0 <= opts["holes"] <= GEN.max_holes and GEN.size_min <= opts["size"] <= GEN.size_max
        seen_holes.add(opts["holes"])
        seen_sizes.append(opts["size"])
    assert len(seen_holes) >= 3 and np.ptp(seen_sizes) > 300


@pytest.mark.parametrize("kwargs, words", [
    (dict(holes=3, size=GEN.size_min), ["3 holes", "do not fit", f"{GEN.size_min:g} mm arena"]),
    (dict(holes=2, regions=3, size=GEN.size_min), ["2 holes", "3 regions", "do not fit"]),
    (dict(regions=GEN.max_regions + 1), ["regions"]),
    (dict(regions=0), ["regions"]),
    (dict(holes=-1), ["holes"]),
    (dict(holes=GEN.max_holes + 1), ["holes"]),
    (dict(size=GEN.size_max * 2), ["size"]),
    (dict(size=float("nan")), ["size"]),
])
def test_impossible_or_bad_options_raise_at_once_naming_the_cause(kwargs, words):
    tic = time.perf_counter()
    with pytest.raises(ArenaError) as err:
        generate_arena(1, **kwargs)
    assert time.perf_counter() - tic < 2.0
    assert str(err.value).startswith("arena generator: ")
    for w in words:
        assert w in str(err.value)


def test_negative_seed_is_refused():
    with pytest.raises(ArenaError, match="seed"):
        generate_arena(-1)


@pytest.mark.parametrize("seed, holes, regions", [(0, 3, 1), (1, 2, 2), (2, 1, 3), (3, 0, 3)])
def test_random_walkers_stay_inside_and_out_of_the_holes(seed, holes, regions):
    arena = generate_arena(seed, holes=holes, regions=regions)
    res = simulate(arena, 100, 20.0, "RW", seed=1, record_every=0.5)
    xy = res.frames.reshape(-1, 2)
    assert shapely.contains_xy(arena.geometry, xy[:, 0], xy[:, 1]).all()
    assert len(res.events) > 0


def test_geojson_round_trip(tmp_path):
    arena = generate_arena(5, holes=2, regions=2)
    path = save_arena_geojson(arena, tmp_path / "deep" / "dir" / "a.geojson")
    back = load_arena_file(path)
    assert back.geometry.equals_exact(arena.geometry, 1e-9)
    assert back.geometry.symmetric_difference(arena.geometry).area < 1e-6
    assert back.truth_interior() == arena.truth_interior() == (1, 2)
    feat = json.loads(path.read_text())
    assert feat["type"] == "Feature" and feat["geometry"]["type"] == "Polygon"
    props = feat["properties"]
    x0, y0, x1, y1 = arena.bounds
    assert props["name"] == "gen-5" and props["source"] == arena.source and props["seed"] == 5
    assert props["holes"] == 2 and props["regions"] == 2
    assert props["size_mm"] == pytest.approx(max(x1 - x0, y1 - y0))
    # a non-generated arena exports too, with no seed
    d3 = arena_to_geojson(builtin_arena("d3"))
    assert d3["properties"]["seed"] is None and d3["properties"]["regions"] == 2


def test_generated_scenarios_cycle_holes_and_scale_agents_with_area():
    from swarm_topo_ros.study.scenarios import generated_scenarios

    scs = generated_scenarios(4, 5, [0, 2, 1], motion="RW", regions=1)
    expect_holes = [[0, 2, 1][k % 3] for k in range(4, 9)]
    assert [s.name for s in scs] == [f"gen{k}-h{h}" for k, h in zip(range(4, 9), expect_holes)]
    assert [s.arena().truth_interior() for s in scs] == [(1, h) for h in expect_holes]
    assert all(s.init_mode == "uniform" and s.duration == GEN.duration and len(s.phases) == 1 for s in scs)
    assert all(s.phases[0].motion == "RW" and s.phases[0].t_end == s.duration for s in scs)
    ref = builtin_arena(GEN.density_reference_arena).geometry.area / GEN.density_reference_agents
    for s in scs:  # the paper's density: agents / area as on the reference arena, up to rounding
        assert s.agents == round(s.arena().geometry.area / ref)
    areas = [s.arena().geometry.area for s in scs]
    assert np.argmax(areas) == np.argmax([s.agents for s in scs])
    # a given density and size
    small = generated_scenarios(0, 2, None, density=1e-4, size=GEN.size_min)
    assert all(s.agents == max(2, round(1e-4 * s.arena().geometry.area)) for s in small)
