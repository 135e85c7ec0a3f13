"""The wall-following track: the arena's boundary rings shrunk by the wall offset.

Agents in the peripheral zone walk along this track, ``wall_offset`` mm from
the wall, so they follow the boundary they are on (outer boundary or a
hole's) around corners.  A random walker that reaches the track is caught by
the wall.  The track is stored as one flat list of M segments with an
arclength coordinate per ring, so that moving and locating many agents is a
handful of compiled loops (:mod:`.track_kernels`).
"""
from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon
from shapely.geometry.polygon import orient

from swarm_topo_ros.sim import track_kernels
from swarm_topo_ros.sim.arena import Arena, ArenaError

#: Intersections closer than this to a leg's start (as a fraction of the
#: leg) are ignored: an agent leaving the wall starts on the track.
EPS_U = 1e-9


@dataclass
class Track:
    """Segments of the wall-following track, mm.

    Attributes:
        region: the shrunk arena (Polygon/MultiPolygon): where random walkers live.
        start: (M, 2) segment start points.
        vec: (M, 2) segment vectors (end - start).
        length: (M,) segment lengths.
        ring: (M,) ring index of each segment.
        s0: (M,) arclength of each segment start within its ring.
        gstart: (M,) arclength of each segment start along all rings concatenated.
        ring_length: (R,) perimeter of each ring.
        ring_offset: (R,) start of each ring on the concatenated arclength axis.
    """

    region: Polygon | MultiPolygon
    start: np.ndarray
    vec: np.ndarray
    length: np.ndarray
    ring: np.ndarray
    s0: np.ndarray
    gstart: np.ndarray
    ring_length: np.ndarray
    ring_offset: np.ndarray

    @classmethod
    def from_arena(cls, arena: Arena, wall_offset: float) -> Track:
        region = arena.geometry.buffer(-wall_offset, join_style="mitre", mitre_limit=10.0)
        if region.is_empty:
            raise ArenaError(arena.source, f"nothing is left of the arena {wall_offset:g} mm from its walls")
        polys = list(region.geoms) if isinstance(region, MultiPolygon) else [region]
        polys = [orient(p, sign=1.0) for p in polys]
        region = MultiPolygon(polys) if len(polys) > 1 else polys[0]
        rings = []
        for p in polys:
            rings.append(np.asarray(p.exterior.coords))
            rings.extend(np.asarray(r.coords) for r in p.interiors)
        starts, vecs, ring_ids, s0s, lens = [], [], [], [], []
        ring_lens: list[float] = []
        for r, coords in enumerate(rings):
            a, b = coords[:-1], coords[1:]
            v = b - a
            ln = np.hypot(v[:, 0], v[:, 1])
            keep = ln > 1e-9
            a, v, ln = a[keep], v[keep], ln[keep]
            starts.append(a)
            vecs.append(v)
            lens.append(ln)
            ring_ids.append(np.full(len(a), r))
            s0s.append(np.concatenate([[0.0], np.cumsum(ln)[:-1]]))
            ring_lens.append(ln.sum())
        ring_length = np.asarray(ring_lens)
        ring_offset = np.concatenate([[0.0], np.cumsum(ring_length)[:-1]])
        ring = np.concatenate(ring_ids)
        s0 = np.concatenate(s0s)
        shapely.prepare(region)
        return cls(region=region, start=np.concatenate(starts), vec=np.concatenate(vecs),
                   length=np.concatenate(lens), ring=ring, s0=s0, gstart=ring_offset[ring] + s0,
                   ring_length=ring_length, ring_offset=ring_offset)

    @functools.cached_property
    def arrays(self) -> tuple[np.ndarray, ...]:
        """(ring_offset, ring_length, gstart, ring, start, vec, length, s0): the arrays the compiled loops
        (:mod:`.track_kernels`, :mod:`.motion_kernels`) take as one argument."""
        return (self.ring_offset, self.ring_length, self.gstart, self.ring, self.start, self.vec, self.length,
                self.s0)

    @property
    def n_rings(self) -> int:
        return int(self.ring_length.size)

    def locate(self, ring: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Points at arclength ``s`` (mm) on rings ``ring``: positions (k, 2) and unit tangents (k, 2).

        ``s`` is wrapped modulo the ring's perimeter; tangents point in the
        ring's direction (region on the left).
        """
        return track_kernels.locate(self.arrays, np.asarray(ring, dtype=np.int64), np.asarray(s, dtype=np.float64))

    def first_hit(self, p0: np.ndarray, p1: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """First crossing of each leg p0 -> p1 (k, 2) with the track.

        Returns ``(hit, seg, along)``: (k,) bool, whether the leg reaches the
        track; (k,) segment index of the first crossing (-1 if none); (k,)
        arclength of the crossing within its ring, mm.
        """
        return track_kernels.first_hit(np.ascontiguousarray(p0, dtype=np.float64),
                                       np.ascontiguousarray(p1, dtype=np.float64), self.start, self.vec,
                                       self.length, self.s0, EPS_U)

    def inside(self, pos: np.ndarray) -> np.ndarray:
        """(k,) bool: points (k, 2) strictly inside the region random walkers live in."""
        return shapely.contains_xy(self.region, pos[:, 0], pos[:, 1])

    def nearest(self, pos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Nearest track point of each of (k, 2) points: (ring (k,), arclength (k,))."""
        return track_kernels.nearest(np.ascontiguousarray(pos, dtype=np.float64), self.start, self.vec,
                                     self.length, self.ring, self.s0)
