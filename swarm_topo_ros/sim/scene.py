"""What a viewer draws of the world, pure (no rclpy): wall and hole rings, motion states, encounter points.

Evaluation only: the emulator's opt-in viewer stream
(:mod:`swarm_topo_ros.nodes.ground_truth_markers`) is built from these;
the mapper never sees any of it.  Everything here is in mm and s.
"""
from __future__ import annotations

import json

import numpy as np

from swarm_topo_ros.sim.arena import Arena
from swarm_topo_ros.sim.motion import ZONE_P, Swarm

#: Motion-state codes of :func:`motion_states`.
STATE_WALK = 0  # central zone, moving (random walk)
STATE_WALL = 1  # peripheral zone, moving (wall following)
STATE_STOPPED = 2  # in a stop, either zone
STATE_NAMES = ("walk", "wall", "stopped")


def arena_rings(arena: Arena) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """(walls, holes): the outer ring of every region and every hole's ring, each a closed
    (m, 2) coordinate array in mm (first point repeated last), in the arena's polygon order."""
    walls: list[np.ndarray] = []
    holes: list[np.ndarray] = []
    for poly in arena.polygons:
        walls.append(np.asarray(poly.exterior.coords, dtype=np.float64)[:, :2])
        holes.extend(np.asarray(r.coords, dtype=np.float64)[:, :2] for r in poly.interiors)
    return walls, holes


def motion_states(swarm: Swarm) -> np.ndarray:
    """(N,) int8 motion state of every agent now: ``STATE_WALK``, ``STATE_WALL`` or ``STATE_STOPPED``.

    Read-only: takes no random draw and changes nothing of the swarm.
    """
    out = np.where(swarm.zone == ZONE_P, STATE_WALL, STATE_WALK).astype(np.int8)
    out[swarm.stopped] = STATE_STOPPED
    return out


def encounter_midpoints(pos_mm: np.ndarray, pairs: np.ndarray) -> np.ndarray:
    """(k, 2) midpoints (mm) of the k pairs ``(i, j)`` ((k, 2) int) of agents at positions (N, 2) mm."""
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    pos = np.asarray(pos_mm, dtype=np.float64).reshape(-1, 2)
    return 0.5 * (pos[pairs[:, 0]] + pos[pairs[:, 1]])


def arena_geojson_text(arena: Arena) -> str:
    """The arena as GeoJSON text (a Feature, mm), the format ``--arena FILE`` reads
    (:func:`swarm_topo_ros.sim.arena.load_arena_file`)."""
    from swarm_topo_ros.sim.arena_generator import arena_to_geojson

    return json.dumps(arena_to_geojson(arena))
