"""Seeded random arenas: convex and concave rooms with holes, rooms joined by narrow passages (mm).

:func:`generate_arena` draws an arena fully determined by its arguments:

- one to three *regions* (rooms), each a rectangle, chamfered rectangle,
  random convex polygon, L, T or U shape, smooth blob or mild star, fitted
  to its own cell; two or three rooms sit in a row (or, for three, an L) and
  are joined by straight passages ``passage_width_min..max`` mm wide,
  attached perpendicularly to a flat side of each room;
- zero to three *holes* (discs, regular polygons, random convex polygons,
  rectangles, elongated bars), each at least ``hole_min_size`` mm across
  and ``hole_clearance`` mm from every wall and every other hole.

All numbers are in :data:`swarm_topo_ros.defaults.ARENA_GENERATOR`.  A draw
that breaks a rule (clearances, the truth map, the wall-following track) is
redrawn; a request no layout of the generator can hold raises
:class:`~swarm_topo_ros.sim.arena.ArenaError` at once, naming the cause.
"""
from __future__ import annotations

import json
import math
from itertools import product
from pathlib import Path
from typing import cast

import numpy as np
import shapely
from shapely import affinity
from shapely.geometry import Polygon, box, mapping

from swarm_topo_ros.defaults import ARENA_GENERATOR, ARENA_SIZES, MOTION, ArenaGeneratorParams
from swarm_topo_ros.sim.arena import Arena, ArenaError, make_arena
from swarm_topo_ros.sim.arena_shapes import OUTER_KINDS, place_holes, room_with_ports

SOURCE = "generator"

# Drawing details (the sizes and clearances that matter are in ArenaGeneratorParams).
_OVERLAP = 1.0  # mm a passage reaches into each room, so the union is one polygon
_SIZE_STEP = 5.0  # mm between the sizes tried for the smallest arena that fits
_WIDTH_STEPS = 40  # widths tried for the stacked rooms of the bent layout


# ----------------------------------------------------------------- packing rule
def _fits(w: float, h: float, n: int, p: ArenaGeneratorParams) -> bool:
    """Whether ``n`` holes of the smallest size fit, with clearances, in a ``w`` x ``h`` mm rectangle."""
    lo, hi = sorted((w, h))
    if lo < p.region_min_size:
        return False
    if n == 0:
        return True
    s1 = p.hole_min_size + 2 * p.hole_clearance + p.fit_slack  # one hole and its clearances
    a, b = hi - s1, lo - s1  # room left for the centres of the holes' inscribed discs
    d = p.hole_min_size + p.hole_clearance  # distance between two centres
    if b < 0:
        return False
    if n == 1:
        return True
    if n == 2:
        return math.hypot(a, b) >= d
    return a >= 2 * d or (a >= d and math.hypot(a / 2, b) >= d)


def _min_side(other: float, n: int, p: ArenaGeneratorParams) -> float:
    """Smallest side (mm, to 1 um) of a rectangle whose other side is ``other`` holding ``n`` holes; inf if none.

    The rule is monotone in each side, so a bisection finds it.
    """
    lo, hi = p.region_min_size, p.size_max
    if _fits(lo, other, n, p):
        return lo
    if not _fits(hi, other, n, p):
        return math.inf
    while hi - lo > 1e-3:
        mid = (lo + hi) / 2
        lo, hi = (lo, mid) if _fits(mid, other, n, p) else (mid, hi)
    return hi


def _splits(k: int, r: int, p: ArenaGeneratorParams) -> list[tuple[int, ...]]:
    return [c for c in product(range(p.max_holes + 1), repeat=r) if sum(c) == k]


def _layouts(size: float, k: int, r: int, p: ArenaGeneratorParams) -> list[tuple[str, tuple[int, ...]]]:
    """Every (layout, holes per region) the packing rule allows in an arena ``size`` mm across."""
    lmin, out = p.passage_length_min, []
    for c in _splits(k, r, p):
        if r == 1 and _fits(size, size, c[0], p):
            out.append(("single", c))
        if r > 1 and sum(_min_side(size, n, p) for n in c) + (r - 1) * lmin <= size:
            out.append(("row", c))
        if r == 3:
            w1 = size - lmin - _min_side(size, c[0], p)  # rooms 1 and 2 stacked, as wide as allowed
            if w1 > 0 and _min_side(w1, c[1], p) + _min_side(w1, c[2], p) + lmin <= size:
                out.append(("bent", c))
    return out


def _smallest_size(k: int, r: int, p: ArenaGeneratorParams) -> float:
    for s in np.arange(p.size_min, p.size_max + _SIZE_STEP / 2, _SIZE_STEP):
        if _layouts(float(s), k, r, p):
            return float(s)
    return math.inf


def _too_small(k: int, r: int, size: float, p: ArenaGeneratorParams) -> str:
    rooms = f" with {r} regions" if r > 1 else ""
    if k == 0:
        return (f"{r} regions of at least {p.region_min_size:g} mm joined by {p.passage_length_min:g} mm "
                f"passages do not fit in a {size:g} mm arena")
    return (f"{k} hole{'s' if k != 1 else ''} of at least {p.hole_min_size:g} mm with {p.hole_clearance:g} mm "
            f"clearance do not fit in a {size:g} mm arena{rooms}")


# ---------------------------------------------------------------------- layout
def _between(rng: np.random.Generator, lo: float, hi: float, bias: float = 0.0) -> float | None:
    """Uniform in [lo, hi] (pulled towards hi by ``bias`` in [0, 1]); None if the interval is empty.

    An interval empty by less than 0.01 mm (rounding of the bisection) gives
    ``hi``: upper bounds are extents, the lower ones have ``fit_slack`` to spare.
    """
    if hi < lo - 1e-2:
        return None
    if hi <= lo:
        return float(hi)
    return float(lo + (hi - lo) * max(rng.uniform(), bias))


def _cells(layout: str, counts: tuple[int, ...], size: float, q: float, rng: np.random.Generator,
           p: ArenaGeneratorParams):
    """Room cells ``[(w, h)]`` and passages ``[(i, j, axis, length)]`` (axis 0: j right of i, 1: above), mm."""
    lmin, lmax = p.passage_length_min, p.passage_length_max
    if layout == "single":
        h = _between(rng, max(_min_side(size, counts[0], p), p.room_aspect_min * size), size, q)
        return None if h is None else ([(size, h)], [])
    r = len(counts)
    if layout == "row":
        wmin = [_min_side(size, n, p) for n in counts]
        spare = size - sum(wmin) - (r - 1) * lmin
        lengths = [lmin + rng.uniform(0, min(lmax - lmin, spare / (2 * (r - 1)))) for _ in range(r - 1)]
        widths = np.asarray(wmin) + (size - sum(wmin) - sum(lengths)) * rng.dirichlet(np.ones(r))
        dims = []
        for w, n in zip(widths, counts):
            lo = max(_min_side(w, n, p), p.room_aspect_min * w)
            h = _between(rng, min(lo, size), min(size, max(lo, w / p.room_aspect_min)), q)
            assert h is not None  # hi >= lo here
            dims.append((float(w), float(h)))
        return dims, [(i, i + 1, 0, lengths[i]) for i in range(r - 1)]
    # bent: rooms 0 -> 1 in a row, room 2 above room 1; passages only as long as the spare room allows
    w0lo = _min_side(size, counts[0], p)
    w1max = size - lmin - w0lo
    stack = [w for w in np.linspace(p.region_min_size, w1max, _WIDTH_STEPS)
             if _min_side(w, counts[1], p) + _min_side(w, counts[2], p) + lmin <= size]
    if not stack:
        return None
    l0 = lmin + rng.uniform(0, min(lmax - lmin, (w1max - stack[0]) / 2)) * (1 - q)
    w1 = _between(rng, stack[0], size - l0 - w0lo, q)
    if w1 is None:
        return None
    w0 = size - l0 - w1
    h1lo = _min_side(w1, counts[1], p)
    w2s = [w for w in np.linspace(p.region_min_size, w1, _WIDTH_STEPS) if h1lo + _min_side(w, counts[2], p) + lmin <= size]
    if not w2s:
        return None
    w2 = _between(rng, w2s[0], w1, q)
    assert w2 is not None  # w2s[0] <= w1 up to the 0.01 mm tolerance
    h2lo = _min_side(w2, counts[2], p)
    l1 = lmin + rng.uniform(0, min(lmax - lmin, max(0.0, size - h1lo - h2lo - lmin) / 2)) * (1 - q)
    h1 = _between(rng, h1lo, size - l1 - h2lo)
    h2 = None if h1 is None else _between(rng, h2lo, size - l1 - h1, q)
    h0 = _between(rng, max(_min_side(w0, counts[0], p), p.room_aspect_min * w0), size, q)
    if None in (h0, h1, h2):
        return None
    return [(w0, h0), (w1, h1), (w2, h2)], [(0, 1, 0, l0), (1, 2, 1, l1)]


def _draw(size: float, k: int, r: int, q: float, rng: np.random.Generator, p: ArenaGeneratorParams):
    """One random geometry (or None) and its holes per region; ``q`` in [0, 1] grows with the failed draws."""
    options = _layouts(size, k, r, p)
    layout, counts = options[int(rng.integers(len(options)))]
    cells = _cells(layout, counts, size, q, rng, p)
    if cells is None:
        return None
    dims, links = cells
    width = [float(rng.uniform(p.passage_width_min, p.passage_width_max)) for _ in links]
    ports: list[dict[str, float]] = [{} for _ in dims]
    for (i, j, axis, _), wd in zip(links, width):
        need = wd + 2 * p.port_margin
        ports[i]["right" if axis == 0 else "top"] = need
        ports[j]["left" if axis == 0 else "bottom"] = need
    rooms, chords, holes = [], [], []
    for (w, h), pt, n in zip(dims, ports, counts):
        kind = "rect" if rng.uniform() < q else OUTER_KINDS[int(rng.integers(len(OUTER_KINDS)))]
        need = max(pt.values(), default=0.0)
        got = room_with_ports(kind, w, h, list(pt), need, rng, p) or room_with_ports("rect", w, h, list(pt), need, rng, p)
        if got is None:
            return None
        placed = place_holes(got[0], n, q, rng, p)
        if placed is None:
            return None
        rooms.append(got[0])
        chords.append(got[1])
        holes.append(placed)
    # place the rooms: x along the row (the arena's extent is exactly ``size``), y so the mouths face each other
    off = [(0.0, 0.0)] + [None] * (len(dims) - 1)
    span = [h for _, h in dims]
    if layout == "bent":
        span[1] = dims[1][1] + links[1][3] + dims[2][1]
    bars = []
    for (i, j, axis, length), wd in zip(links, width):
        a, b = ("right", "left") if axis == 0 else ("top", "bottom")
        gl, gh = (off[i][1 - axis] + v for v in chords[i][a])
        lo, hi = chords[j][b]
        need = wd + 2 * p.port_margin
        if axis == 0:
            done = [(o, span[m]) for m, o in enumerate(off) if o is not None]
            ymin = min(o[1] for o, _ in done)
            ymax = max(o[1] + s for o, s in done)
            shift = _between(rng, max(gl + need - hi, ymax - size), min(gh - need - lo, ymin + size - span[j]))
            if shift is None:
                return None
            off[j] = (off[i][0] + dims[i][0] + length, shift)
        else:
            shift = _between(rng, max(gl + need - hi, off[i][0]), min(gh - need - lo, off[i][0] + dims[i][0] - dims[j][0]))
            if shift is None:
                return None
            off[j] = (shift, off[i][1] + dims[i][1] + length)
        ml, mh = max(gl, off[j][1 - axis] + lo), min(gh, off[j][1 - axis] + hi)
        mid = _between(rng, ml + p.port_margin + wd / 2, mh - p.port_margin - wd / 2)
        if mid is None:
            return None
        end_i = off[i][axis] + dims[i][axis] - _OVERLAP
        end_j = off[j][axis] + _OVERLAP
        bars.append(box(end_i, mid - wd / 2, end_j, mid + wd / 2) if axis == 0
                    else box(mid - wd / 2, end_i, mid + wd / 2, end_j))
    parts = []
    for room, hs, (ox, oy) in zip(rooms, holes, cast(list[tuple[float, float]], off)):
        parts.append(affinity.translate(room.difference(shapely.union_all(hs)) if hs else room, ox, oy))
    geom = shapely.union_all(parts + bars)
    turn = int(rng.integers(8))  # one of the 8 symmetries of the square keeps the extents exact
    flip = turn >= 4

    def move(c: np.ndarray) -> np.ndarray:
        x, y = (c[:, 0], c[:, 1]) if not flip else (c[:, 0], -c[:, 1])
        for _ in range(turn % 4):
            x, y = -y, x
        return np.column_stack([x, y])

    geom = shapely.transform(geom, move)
    x0, y0, x1, y1 = geom.bounds
    return affinity.translate(geom, -(x0 + x1) / 2, -(y0 + y1) / 2), counts


def smallest_clearance(arena: Arena) -> float:
    """The smallest distance (mm) between two holes or between a hole and the outer wall; inf without holes."""
    best = math.inf
    for poly in arena.polygons:
        holes = [Polygon(r) for r in poly.interiors]
        for i, h in enumerate(holes):
            best = min([best, poly.exterior.distance(h)] + [h.distance(o) for o in holes[i + 1:]])
    return best


def _accept(arena: Arena, counts: tuple[int, ...], p: ArenaGeneratorParams) -> bool:
    """The draw has the asked-for truth, the truth map sees every region and hole, the tracks do not merge."""
    k, r = sum(counts), len(counts)
    if arena.truth_interior() != (1, k):
        return False
    tmap = arena.truth_map()
    if (len(tmap["regions"]) != r or tmap["passages"] != r - 1
            or sorted(x["holes"] for x in tmap["regions"]) != sorted(counts)):
        return False
    track = arena.geometry.buffer(-MOTION.wall_offset, join_style="mitre", mitre_limit=10.0)  # as sim/track.py
    if not isinstance(track, Polygon) or len(track.interiors) != k:
        return False
    return smallest_clearance(arena) >= p.hole_clearance - 1e-6


# ------------------------------------------------------------------ public API
def _check_options(seed, holes, regions, size, p: ArenaGeneratorParams) -> None:
    def is_int(v) -> bool:
        return isinstance(v, (int, np.integer)) and not isinstance(v, bool)

    if not is_int(seed) or seed < 0:
        raise ArenaError(SOURCE, f"the seed must be an integer >= 0, got {seed!r}")
    if holes is not None and (not is_int(holes) or not 0 <= holes <= p.max_holes):
        raise ArenaError(SOURCE, f"holes must be an integer in 0..{p.max_holes}, got {holes!r}")
    if regions is not None and (not is_int(regions) or not 1 <= regions <= p.max_regions):
        raise ArenaError(SOURCE, f"regions must be an integer in 1..{p.max_regions}, got {regions!r}")
    if size is not None and (isinstance(size, bool) or not isinstance(size, (int, float, np.integer, np.floating))
                             or not math.isfinite(size) or not p.size_min <= size <= p.size_max):
        raise ArenaError(SOURCE, f"the size must be a number of mm in {p.size_min:g}..{p.size_max:g}, got {size!r}")
    w = ARENA_SIZES.narrow_passage
    if not (p.passage_width_max < w < min(p.hole_clearance, p.arm_min, p.region_min_size)):
        raise ArenaError(SOURCE, f"the generator's parameters contradict the truth map: passages must be narrower "
                                 f"and clearances, arms and rooms wider than ArenaSizes.narrow_passage ({w:g} mm)")


def resolve_options(seed: int, holes: int | None = None, regions: int | None = None, size: float | None = None,
                    params: ArenaGeneratorParams = ARENA_GENERATOR) -> tuple[int, int, float]:
    """The (holes, regions, size in mm) :func:`generate_arena` uses for these arguments.

    ``regions`` None = ``params.default_regions`` (1); ``size`` None = random
    in [the smallest that fits x ``size_margin``, ``size_max``], whole mm;
    ``holes`` None = random among the counts that fit.  Raises
    :class:`ArenaError` naming the cause when the request cannot be met.
    """
    p = params
    _check_options(seed, holes, regions, size, p)
    r = p.default_regions if regions is None else int(regions)
    rng = np.random.default_rng([int(seed), 0])
    if size is None:
        smallest = _smallest_size(holes or 0, r, p)
        if not math.isfinite(smallest):
            raise ArenaError(SOURCE, _too_small(holes or 0, r, p.size_max, p))
        size = float(round(rng.uniform(min(p.size_max, max(p.size_min, smallest * p.size_margin)), p.size_max)))
    size = float(size)
    if holes is None:
        fit = [n for n in range(p.max_holes + 1) if _layouts(size, n, r, p)]
        if not fit:
            raise ArenaError(SOURCE, _too_small(0, r, size, p))
        holes = fit[int(rng.integers(len(fit)))]
    elif not _layouts(size, int(holes), r, p):
        raise ArenaError(SOURCE, _too_small(int(holes), r, size, p))
    return int(holes), r, size


def generate_arena(seed: int, holes: int | None = None, regions: int | None = None, size: float | None = None,
                   params: ArenaGeneratorParams = ARENA_GENERATOR) -> Arena:
    """A random arena fully determined by the arguments.

    Args:
        seed: integer >= 0.
        holes: number of holes, 0..``max_holes`` (None: random among those that fit).
        regions: rooms joined by narrow passages, 1..``max_regions`` (None: 1).
        size: the arena's largest extent (bounding-box side), mm, in
            ``size_min..size_max`` (None: random).
        params: the generator's numbers; ``hole_min_size`` (mm) is the smallest hole width
            (``swarm-topo arena generate --min-hole``).

    Returns:
        A validated :class:`Arena` named ``gen-<seed>`` with source
        ``generator:seed=K,holes=H,regions=R,size=S`` (``,min_hole=M`` when
        ``hole_min_size`` is not the default; the resolved values:
        calling again with them gives the same geometry), centred on the
        origin, with ``truth_interior() == (1, H)`` and ``R`` regions in
        ``truth_map()`` holding the ``H`` holes.

    Raises:
        ArenaError: bad or impossible options, or no valid draw within
        ``params.max_tries`` (the message names the cause).
    """
    p = params
    k, r, size = resolve_options(seed, holes, regions, size, p)
    rng = np.random.default_rng([int(seed), 1, k, r, int(round(size * 1000))])
    source = f"{SOURCE}:seed={int(seed)},holes={k},regions={r},size={size:.10g}"
    if p.hole_min_size != ARENA_GENERATOR.hole_min_size:
        source += f",min_hole={p.hole_min_size:.10g}"
    for attempt in range(p.max_tries):
        drawn = _draw(size, k, r, attempt / max(1, p.max_tries - 1), rng, p)
        if drawn is None or not drawn[0].is_valid or not isinstance(drawn[0], Polygon):
            continue
        try:
            arena = make_arena(drawn[0], f"gen-{int(seed)}", source)
        except ArenaError:
            continue
        if _accept(arena, drawn[1], p):
            return arena
    raise ArenaError(SOURCE, f"no valid draw of {k} holes in {r} region(s) in a {size:g} mm arena within "
                             f"{p.max_tries} tries (seed {seed}); a larger size or fewer holes would fit better")


def generator_options(source: str) -> dict | None:
    """``{"seed", "holes", "regions", "size"}`` from a ``generator:...`` source string, else None."""
    if not source.startswith(SOURCE + ":"):
        return None
    try:
        kv = dict(item.split("=", 1) for item in source.split(":", 1)[1].split(","))
        return {"seed": int(kv["seed"]), "holes": int(kv["holes"]), "regions": int(kv["regions"]),
                "size": float(kv["size"])}
    except (KeyError, ValueError):
        return None


def _lists(obj):  # GeoJSON wants lists, shapely's mapping() gives tuples
    return [_lists(v) for v in obj] if isinstance(obj, (list, tuple)) else obj


def arena_to_geojson(arena: Arena) -> dict:
    """A GeoJSON Feature of the arena: Polygon/MultiPolygon geometry in mm and properties
    ``name, source, seed`` (None unless generated), ``holes, regions`` (from the truth map), ``size_mm``
    (largest bounding-box side), ``units``.  :func:`~swarm_topo_ros.sim.arena.load_arena_file` reads it back.
    """
    x0, y0, x1, y1 = arena.bounds
    geometry = mapping(arena.geometry)
    geometry = {"type": geometry["type"], "coordinates": _lists(geometry["coordinates"])}
    opts = generator_options(arena.source) or {}
    return {"type": "Feature", "geometry": geometry,
            "properties": {"name": arena.name, "source": arena.source, "seed": opts.get("seed"),
                           "holes": arena.truth_interior()[1], "regions": len(arena.truth_map()["regions"]),
                           "size_mm": float(max(x1 - x0, y1 - y0)), "units": "mm"}}


def save_arena_geojson(arena: Arena, path: str | Path) -> Path:
    """Write :func:`arena_to_geojson` to ``path`` (parent directories created); returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(arena_to_geojson(arena), indent=1) + "\n")
    return path
