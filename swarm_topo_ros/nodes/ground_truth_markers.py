"""Evaluation-only viewer stream: the world as ``visualization_msgs/MarkerArray`` and the arena as GeoJSON.

Published by the emulator when its ``publish_ground_truth`` parameter is true
(the launcher's ``--ground-truth``), at every ground-truth sample
(``ground_truth_period`` s of sim time, the samples of ``/ground_truth/poses``):

- ``ROS.ground_truth_markers_topic`` (``/ground_truth/markers``), one
  MarkerArray per sample, frame ``ROS.ground_truth_frame``, metres, z = 0,
  every ``header.stamp`` the sample's sim time:

  ====================  ===========  =======================================================
  ns                    type         what
  ====================  ===========  =======================================================
  ``walls``, id k       LINE_STRIP   outer ring of the arena's region k (closed)
  ``holes``, id k       LINE_STRIP   ring of hole k (closed)
  ``agents``, id 0      POINTS       every agent, point i = agent i, ``colors[i]`` its motion
                                     state (:data:`~swarm_topo_ros.defaults.VIEWER`: random walk,
                                     wall following, stopped)
  ``encounters``, id b  SPHERE_LIST  midpoints of the pairs whose encounter began since the
                                     previous sample (sample b), ``lifetime`` =
                                     ``VIEWER.encounter_lifetime`` s; left out when none
  ====================  ===========  =======================================================

  The first array starts with a ``DELETEALL`` marker (clears what an earlier
  run left in a viewer).  Walls and holes are repeated in every array, so a
  viewer that joins or seeks late still draws them.
- ``ROS.ground_truth_arena_topic`` (``/ground_truth/arena``), ``std_msgs/String``
  holding the arena as GeoJSON text in mm (the format ``--arena FILE`` reads),
  published once, transient local (latched).

The base station never subscribes to either; reading the world takes no
random draw, so the run is the same with or without them.
"""
from __future__ import annotations

import numpy as np
from builtin_interfaces.msg import Duration
from geometry_msgs.msg import Point
from rclpy.node import Node
from std_msgs.msg import ColorRGBA, Header, String
from visualization_msgs.msg import Marker, MarkerArray

from swarm_topo_ros.defaults import ROS, VIEWER, ViewerParams
from swarm_topo_ros.nodes.convert import ns_to_time
from swarm_topo_ros.nodes.ground_truth import MM_PER_M
from swarm_topo_ros.nodes.qos import ground_truth_arena_qos, ground_truth_qos
from swarm_topo_ros.sim.arena import Arena
from swarm_topo_ros.sim.motion import Swarm
from swarm_topo_ros.sim.scene import (
    STATE_STOPPED,
    STATE_WALK,
    STATE_WALL,
    arena_geojson_text,
    arena_rings,
    encounter_midpoints,
    motion_states,
)
from swarm_topo_ros.timebase import seconds_to_ns

__all__ = ["GroundTruthMarkers", "scene_markers"]

#: int32 marker ids: the encounter batch id wraps below this.
_ID_WRAP = 2**31 - 1


def _color(rgba) -> ColorRGBA:
    r, g, b, a = (float(c) for c in rgba)
    return ColorRGBA(r=r, g=g, b=b, a=a)


def _points(xy_mm: np.ndarray) -> list[Point]:
    """(m, 2) mm -> m Points in m (z = 0)."""
    return [Point(x=float(x), y=float(y)) for x, y in np.asarray(xy_mm, dtype=np.float64).reshape(-1, 2) / MM_PER_M]


def _marker(header: Header, ns: str, mid: int, kind: int, size_mm: float, rgba) -> Marker:
    m = Marker(header=header, ns=ns, id=int(mid), type=kind, action=Marker.ADD, color=_color(rgba))
    m.scale.x = m.scale.y = m.scale.z = float(size_mm) / MM_PER_M
    return m


def scene_markers(t: float, walls: list[np.ndarray], holes: list[np.ndarray], pos_mm: np.ndarray,
                  states: np.ndarray, encounters_mm: np.ndarray, batch: int, *, first: bool = False,
                  style: ViewerParams = VIEWER) -> MarkerArray:
    """The MarkerArray of one sample (see the module docstring).

    Args:
        t: sim time of the sample, s (every stamp).
        walls, holes: closed rings, each (m, 2) mm (:func:`~swarm_topo_ros.sim.scene.arena_rings`).
        pos_mm: (N, 2) agent positions, mm.
        states: (N,) motion states (:func:`~swarm_topo_ros.sim.scene.motion_states`).
        encounters_mm: (k, 2) encounter midpoints since the previous sample, mm (k may be 0).
        batch: id of the encounters marker (the sample's index).
        first: prepend a ``DELETEALL`` marker.
    """
    header = Header(stamp=ns_to_time(seconds_to_ns(t)), frame_id=ROS.ground_truth_frame)
    out: list[Marker] = []
    if first:
        out.append(Marker(header=header, action=Marker.DELETEALL))
    for ns, rings, rgba in (("walls", walls, style.wall_color), ("holes", holes, style.hole_color)):
        for k, ring in enumerate(rings):
            m = _marker(header, ns, k, Marker.LINE_STRIP, style.wall_width, rgba)
            m.points = _points(ring)
            out.append(m)
    agents = _marker(header, "agents", 0, Marker.POINTS, style.agent_size, style.walk_color)
    agents.points = _points(pos_mm)
    palette = {STATE_WALK: _color(style.walk_color), STATE_WALL: _color(style.wall_follow_color),
               STATE_STOPPED: _color(style.stopped_color)}
    agents.colors = [palette[int(s)] for s in np.asarray(states).reshape(-1)]
    out.append(agents)
    enc = np.asarray(encounters_mm, dtype=np.float64).reshape(-1, 2)
    if len(enc):
        m = _marker(header, "encounters", int(batch) % _ID_WRAP, Marker.SPHERE_LIST, style.encounter_size,
                    style.encounter_color)
        life_ns = seconds_to_ns(style.encounter_lifetime)
        m.lifetime = Duration(sec=life_ns // 1_000_000_000, nanosec=life_ns % 1_000_000_000)
        m.points = _points(enc)
        out.append(m)
    return MarkerArray(markers=out)


class GroundTruthMarkers:
    """The viewer stream of one emulator: arena GeoJSON at construction, markers at each sample.

    Args:
        node: the publishing node (the emulator).
        arena: the arena (mm).
        style: sizes, lifetime and colours (default :data:`~swarm_topo_ros.defaults.VIEWER`).

    Attributes:
        samples: MarkerArrays published so far.
        encounters: encounter midpoints published so far.
    """

    def __init__(self, node: Node, arena: Arena, style: ViewerParams = VIEWER) -> None:
        self.style = style
        self._walls, self._holes = arena_rings(arena)
        self._pending: list[np.ndarray] = []  # (k, 2) mm midpoints of the encounters since the last sample
        self.samples = 0
        self.encounters = 0
        self._markers_pub = node.create_publisher(MarkerArray, ROS.ground_truth_markers_topic, ground_truth_qos())
        self._arena_pub = node.create_publisher(String, ROS.ground_truth_arena_topic, ground_truth_arena_qos())
        self._arena_pub.publish(String(data=arena_geojson_text(arena)))

    def update(self, t: float, swarm: Swarm, pairs: np.ndarray | None, sample: bool) -> None:
        """After a step at sim time ``t`` (s): note the step's encounter onsets ``pairs`` ((k, 2) agent
        indices, or None), and if ``sample`` publish the markers of the swarm's current state."""
        if pairs is not None and len(pairs):
            self._pending.append(encounter_midpoints(swarm.pos, pairs))
        if not sample:
            return
        enc = np.concatenate(self._pending) if self._pending else np.zeros((0, 2))
        self._pending = []
        self._markers_pub.publish(scene_markers(t, self._walls, self._holes, swarm.pos, motion_states(swarm), enc,
                                                self.samples, first=self.samples == 0, style=self.style))
        self.samples += 1
        self.encounters += len(enc)
