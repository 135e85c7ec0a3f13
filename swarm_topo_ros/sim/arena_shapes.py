"""Shapes of the random arena generator: rooms with flat passage mouths, and holes placed with clearances (mm).

Used by :mod:`swarm_topo_ros.sim.arena_generator`.  The sizes and clearances
that matter come from :class:`~swarm_topo_ros.defaults.ArenaGeneratorParams`;
the constants below only vary how rooms and holes look.
"""
from __future__ import annotations

import math

import numpy as np
import shapely
from shapely import affinity
from shapely.geometry import LineString, Polygon, box

from swarm_topo_ros.defaults import ArenaGeneratorParams

#: Room shapes: convex (rect, chamfer, convex) and concave (L, T, U, blob, star).
OUTER_KINDS = ("rect", "chamfer", "convex", "L", "T", "U", "blob", "star")
#: Hole shapes: disc (a regular polygon of disc_vertices), regular polygon, random convex polygon, rectangle, bar.
HOLE_KINDS = ("disc", "ngon", "polygon", "rect", "bar")

# Shape details: they only vary how rooms and holes look; the sizes and
# clearances that matter are in ArenaGeneratorParams.
_NOTCH_MAX = 0.6  # an L/T/U notch takes at most this fraction of its side
_CHAMFER = (0.1, 0.3)  # chamfer legs, fraction of the room's smaller side
_CHAMFER_P = 0.7  # probability that a corner is chamfered
_VERTICES = (5, 10)  # random convex polygons (rooms and holes): vertices in [5, 10)
_JITTER = 0.35  # their angles: equally spaced +- this fraction of the spacing
_HOLE_RADII = (0.75, 1.0)  # radii of a convex hole's vertices (relative)
_NGON = (3, 9)  # regular-polygon holes: vertices in [3, 9)
_BLOB_VERTICES = 72
_BLOB_AMPLITUDE = (0.15, 0.3)  # summed relative amplitude of the 2-, 3- and 4-lobe terms
_STAR_POINTS = (5, 8)  # star rooms: points in [5, 8)
_STAR_INNER = (0.7, 0.85)  # inner radius relative to the outer one (mild spikes)
_STAR_JITTER = 0.05  # relative jitter of every star vertex
_PORT_GROW = 0.12  # a curved room's box grows by this fraction of the cell per short mouth
_PORT_TRIES = 6
_EPS = 1e-3  # mm: the mouth is measured this far inside the cell side


# ---------------------------------------------------------------- outer shapes
def _fit(poly: Polygon, bx: tuple[float, float, float, float]) -> Polygon:
    """``poly`` scaled and moved so its bounds are exactly ``bx`` = (x0, y0, x1, y1), mm."""
    x0, y0, x1, y1 = poly.bounds
    sx, sy = (bx[2] - bx[0]) / (x1 - x0), (bx[3] - bx[1]) / (y1 - y0)
    return shapely.transform(poly, lambda c: np.column_stack([bx[0] + (c[:, 0] - x0) * sx,
                                                             bx[1] + (c[:, 1] - y0) * sy]))


def _rot90(poly: Polygon, k: int, a: float, b: float) -> Polygon:
    """A shape drawn in [0, a] x [0, b] turned by k quarter turns into [0, a] x [0, b] or [0, b] x [0, a]."""
    for _ in range(k % 4):
        poly = shapely.transform(poly, lambda c, b=b: np.column_stack([b - c[:, 1], c[:, 0]]))
        a, b = b, a
    return poly


def _radial(radius: np.ndarray) -> Polygon:
    """A star-shaped polygon with the given (n,) radii at equally spaced angles."""
    ang = np.linspace(0.0, 2 * np.pi, len(radius), endpoint=False)
    return Polygon(np.column_stack([radius * np.cos(ang), radius * np.sin(ang)]))


def _rectilinear(kind: str, a: float, b: float, rng: np.random.Generator, p: ArenaGeneratorParams) -> Polygon | None:
    """L (corner notch), T (two bottom notches) or U (top notch) in [0, a] x [0, b] mm; None if too small."""
    arm, notch = p.arm_min, p.notch_min

    def span(total: float, keep: float) -> float | None:  # a notch width leaving ``keep`` mm
        hi = min(total - keep, _NOTCH_MAX * total)
        return None if hi < notch else float(rng.uniform(notch, hi))

    room = box(0.0, 0.0, a, b)
    if kind == "L":
        nx, ny = span(a, arm), span(b, arm)
        return None if nx is None or ny is None else room.difference(box(a - nx, b - ny, a, b))
    if kind == "U":
        ny = span(b, arm)
        if ny is None or a < 2 * arm + notch:
            return None
        x0 = rng.uniform(arm, a - arm - notch)
        x1 = rng.uniform(x0 + notch, a - arm)
        return room.difference(box(x0, b - ny, x1, b))
    ny = span(b, arm)  # T: a bar on top, a stem below
    if ny is None or a < arm + 2 * notch:
        return None
    left = rng.uniform(notch, (a - arm) / 2)
    right = rng.uniform(notch, a - arm - left) if a - arm - left > notch else None
    if right is None:
        return None
    return room.difference(box(0.0, 0.0, left, ny)).difference(box(a - right, 0.0, a, ny))


def _outer(kind: str, w: float, h: float, rng: np.random.Generator, p: ArenaGeneratorParams) -> Polygon | None:
    """A room of ``kind`` whose bounds are [0, w] x [0, h] mm (None if that kind does not fit)."""
    if kind == "rect":
        return box(0.0, 0.0, w, h)
    if kind == "chamfer":
        c = rng.uniform(*_CHAMFER, 4) * min(w, h) * (rng.uniform(0, 1, 4) < _CHAMFER_P)
        pts = [(c[0], 0), (w - c[1], 0), (w, c[1]), (w, h - c[2]), (w - c[2], h), (c[3], h), (0, h - c[3]), (0, c[0])]
        return Polygon(pts).buffer(0)
    if kind in ("L", "T", "U"):
        k = int(rng.integers(4))
        a, b = (w, h) if k % 2 == 0 else (h, w)
        shape = _rectilinear(kind, a, b, rng, p)
        return None if shape is None else _rot90(shape, k, a, b)
    if kind == "convex":
        n = int(rng.integers(*_VERTICES))
        ang = 2 * np.pi * (np.arange(n) + rng.uniform(-_JITTER, _JITTER, n)) / n
        shape = shapely.MultiPoint(np.column_stack([np.cos(ang), np.sin(ang)])).convex_hull
    elif kind == "blob":
        t = np.linspace(0.0, 2 * np.pi, _BLOB_VERTICES, endpoint=False)
        amp = rng.uniform(0.0, 1.0, 3)
        amp *= rng.uniform(*_BLOB_AMPLITUDE) / amp.sum()
        r = 1.0 + sum(a * np.cos(m * t + rng.uniform(0, 2 * np.pi)) for m, a in zip((2, 3, 4), amp))
        shape = _radial(r)
    else:  # star: alternating outer and inner vertices, mild spikes
        m = int(rng.integers(*_STAR_POINTS))
        r = np.ones(2 * m)
        r[1::2] = rng.uniform(*_STAR_INNER)
        shape = _radial(r * rng.uniform(1 - _STAR_JITTER, 1 + _STAR_JITTER, 2 * m))
    return _fit(shape, (0.0, 0.0, w, h))


#: The axis a side of a cell is perpendicular to (0: x, 1: y).
_SIDE_AXIS = {"left": 0, "right": 0, "bottom": 1, "top": 1}


def _chord(room: Polygon, side: str, w: float, h: float) -> tuple[float, float]:
    """The longest stretch (lo, hi) of the flat wall on ``side`` of a room in [0, w] x [0, h], mm."""
    eps = _EPS
    line = {"left": LineString([(eps, -1), (eps, h + 1)]), "right": LineString([(w - eps, -1), (w - eps, h + 1)]),
            "bottom": LineString([(-1, eps), (w + 1, eps)]), "top": LineString([(-1, h - eps), (w + 1, h - eps)])}[side]
    axis = 1 - _SIDE_AXIS[side]  # the mouth runs along the other axis
    cut = room.intersection(line)
    pieces = [g for g in getattr(cut, "geoms", [cut]) if isinstance(g, LineString) and not g.is_empty]
    if not pieces:
        return 0.0, 0.0
    best = max(pieces, key=lambda g: g.length)
    vals = np.asarray(best.coords)[:, axis]
    return float(vals.min()), float(vals.max())


def room_with_ports(kind: str, w: float, h: float, ports: list[str], port_len: float,
                    rng: np.random.Generator, p: ArenaGeneratorParams):
    """A room in [0, w] x [0, h] mm with a flat stretch >= ``port_len`` on every side in ``ports``.

    Curved rooms are drawn in a box stretched out on the port sides and cut
    back to the cell, which leaves a flat wall there.  Returns ``(room,
    {side: (lo, hi)})`` or None.
    """
    ext = dict.fromkeys(ports, 0.0)
    for _ in range(_PORT_TRIES):
        x0, x1 = -ext.get("left", 0.0), w + ext.get("right", 0.0)
        y0, y1 = -ext.get("bottom", 0.0), h + ext.get("top", 0.0)
        shape = _outer(kind, x1 - x0, y1 - y0, rng, p)
        if shape is None:
            return None
        room = affinity.translate(shape, x0, y0).intersection(box(0.0, 0.0, w, h))
        if not isinstance(room, Polygon) or room.is_empty:
            return None
        chords = {s: _chord(room, s, w, h) for s in ports}
        short = [s for s, (lo, hi) in chords.items() if hi - lo < port_len]
        if not short:
            return room, chords
        for s in short:
            ext[s] += _PORT_GROW * (w if _SIDE_AXIS[s] == 0 else h)
    return None


# ----------------------------------------------------------------------- holes
def _hole(kind: str, size: float, rng: np.random.Generator, p: ArenaGeneratorParams) -> Polygon:
    """A hole whose largest inscribed disc has diameter >= ``size`` mm, that disc centred at the origin."""
    half = size / 2
    if kind in ("disc", "ngon"):
        n = p.disc_vertices if kind == "disc" else int(rng.integers(*_NGON))
        r = half / math.cos(math.pi / n)  # apothem = half
        ang = rng.uniform(0, 2 * np.pi) + np.arange(n) * 2 * np.pi / n
        return Polygon(np.column_stack([r * np.cos(ang), r * np.sin(ang)]))
    if kind in ("rect", "bar"):
        lo, hi = p.rect_aspect if kind == "rect" else p.bar_aspect
        length = size * rng.uniform(lo, hi)
        shape = box(-length / 2, -half, length / 2, half)
        return affinity.rotate(shape, rng.uniform(0, 180), origin=(0, 0))
    n = int(rng.integers(*_VERTICES))
    ang = 2 * np.pi * (np.arange(n) + rng.uniform(-_JITTER, _JITTER, n)) / n
    rad = rng.uniform(*_HOLE_RADII, n)
    shape = shapely.MultiPoint(np.column_stack([rad * np.cos(ang), rad * np.sin(ang)])).convex_hull
    line = shapely.maximum_inscribed_circle(shape, 1e-4)
    cx, cy = line.coords[0]
    scale = half / line.length  # the found disc is never larger than the true one
    return affinity.scale(affinity.translate(shape, -cx, -cy), scale, scale, origin=(0, 0))


def _place_one(room: Polygon, holes: list[Polygon], kind: str, size: float, hug: bool, rng: np.random.Generator,
               p: ArenaGeneratorParams) -> Polygon | None:
    """A hole of ``kind`` and ``size`` mm at a random free place in ``room``, or None.

    ``hug``: try the candidate places closest to the edge of the free space
    first (packs the holes tightly, for rooms with little spare room).
    """
    c = p.hole_clearance
    free = room.buffer(-(c + size / 2))  # where the centre of the hole's inscribed disc may go
    for h in holes:
        free = free.difference(h.buffer(c + size / 2))
    if free.is_empty:
        return None
    shapely.prepare(free)
    fx0, fy0, fx1, fy1 = free.bounds
    cand = np.column_stack([rng.uniform(fx0, fx1, 4 * p.hole_tries), rng.uniform(fy0, fy1, 4 * p.hole_tries)])
    cand = cand[shapely.contains_xy(free, cand[:, 0], cand[:, 1])][: p.hole_tries]
    if hug and len(cand):
        cand = cand[np.argsort(shapely.distance(free.boundary, shapely.points(cand)))]
    for x, y in cand:
        hole = affinity.translate(_hole(kind, size, rng, p), x, y)
        if room.contains(hole) and room.exterior.distance(hole) >= c and all(hole.distance(o) >= c for o in holes):
            return hole
    return None


def place_holes(room: Polygon, n: int, q: float, rng: np.random.Generator,
                p: ArenaGeneratorParams) -> list[Polygon] | None:
    """``n`` holes inside ``room`` with every clearance, or None.

    A hole that finds no place is tried smaller, then as the smallest disc;
    later draws (``q`` -> 1) start from smaller holes and more discs, packed
    against the walls more often.
    """
    holes: list[Polygon] = []
    x0, y0, x1, y1 = room.bounds
    top = max(p.hole_min_size, p.hole_max_fraction * min(x1 - x0, y1 - y0))
    for _ in range(n):
        size = p.hole_min_size + (top - p.hole_min_size) * rng.uniform(0, 1) * (1 - q)
        kind = "disc" if rng.uniform() < q else HOLE_KINDS[int(rng.integers(len(HOLE_KINDS)))]
        for k_try, s_try in ((kind, size), (kind, (size + p.hole_min_size) / 2), ("disc", p.hole_min_size)):
            hole = _place_one(room, holes, k_try, s_try, rng.uniform() < q, rng, p)
            if hole is not None:
                holes.append(hole)
                break
        else:
            return None
    return holes
