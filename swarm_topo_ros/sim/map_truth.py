"""The truth a run's final map is judged against: the arena restricted to the rooms the swarm covered.

A room (a region of :meth:`Arena.map_regions`) is *covered* when at least
``ExploredParams.region_coverage`` of it lay within one encounter distance
(``ExploredParams.radius``, mm) of an agent at some sampled time of the run.
The truth is then the free space of the covered rooms:

- ``components``: the arena's polygons that hold a covered room;
- ``holes``: ``[fewest, most]`` a correct map may state: the covered rooms'
  holes of at least ``resolved_hole_diameter`` (area-equivalent, mm) must be
  counted, those between ``min_hole_diameter`` and it may be;
- ``boundaries``: ``components + holes`` closed wall circles, the same range.

docs/mapping.md has the measured coverage fractions that chose the
threshold.  Evaluation only: the mapper never sees positions.  Pure
numpy/shapely; positions in mm.
"""
from __future__ import annotations

import numpy as np
import shapely
from scipy.spatial import cKDTree
from shapely.geometry import Polygon

from swarm_topo_ros.defaults import EXPLORED, ExploredParams
from swarm_topo_ros.sim.arena import Arena
from swarm_topo_ros.sim.explored import ring_diameter

__all__ = ["map_truth", "region_coverage"]


def region_coverage(regions: list[Polygon], frames: np.ndarray, params: ExploredParams = EXPLORED) -> list[float]:
    """Per region, the fraction of it (in [0, 1]) within ``params.radius`` of a recorded position.

    ``frames``: (T, N, 2) or (M, 2) positions, mm.  Measured on a grid of
    ``params.radius`` spacing (at least 16 points per region).
    """
    pts = np.asarray(frames, dtype=np.float64).reshape(-1, 2)
    tree = cKDTree(pts) if len(pts) else None
    out = []
    for reg in regions:
        x0, y0, x1, y1 = reg.bounds
        step = min(params.radius, max(x1 - x0, y1 - y0) / 4)
        mx, my = np.meshgrid(np.arange(x0 + step / 2, x1, step), np.arange(y0 + step / 2, y1, step))
        gx, gy = mx.ravel(), my.ravel()
        inside = shapely.contains_xy(reg, gx, gy)
        grid = np.column_stack([gx[inside], gy[inside]])
        if tree is None or len(grid) == 0:
            out.append(0.0)
            continue
        d, _ = tree.query(grid, k=1, distance_upper_bound=params.radius)
        out.append(float(np.isfinite(d).mean()))
    return out


def map_truth(arena: Arena, frames: np.ndarray | None = None, params: ExploredParams = EXPLORED,
              regions: list[Polygon] | None = None) -> dict:
    """The truth of the covered rooms (module docstring) from the run's positions ``frames`` (T, N, 2), mm.

    ``frames`` None: every room counts as covered (the whole arena's truth).
    ``regions``: ``arena.map_regions()[0]`` if already computed.  Returns
    ``{"components": int, "holes": [lo, hi], "boundaries": [lo, hi], "rooms": covered rooms,
    "coverage": [per room], "covered": [per room], "hole_diameters": [mm, of every covered hole of at
    least min_hole_diameter, largest first]}``.
    """
    rooms = arena.map_regions()[0] if regions is None else regions
    coverage = [1.0] * len(rooms) if frames is None else region_coverage(rooms, frames, params)
    covered = [c >= params.region_coverage for c in coverage]
    kept = [r for r, c in zip(rooms, covered) if c]
    diam = [ring_diameter(h) for r in kept for h in r.interiors]
    lo = sum(1 for d in diam if d >= params.resolved_hole_diameter)
    hi = sum(1 for d in diam if d >= params.min_hole_diameter)
    components = sum(1 for p in arena.polygons if any(p.buffer(1.0).intersects(r) for r in kept))
    return {"components": components, "holes": [lo, hi], "boundaries": [components + lo, components + hi],
            "rooms": len(kept), "coverage": [round(c, 4) for c in coverage], "covered": covered,
            "hole_diameters": sorted((round(d, 1) for d in diam if d >= params.min_hole_diameter), reverse=True)}
