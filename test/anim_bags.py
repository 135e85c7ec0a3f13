"""Small run bags for the animation tests, written with the repository's BagWriter (rclpy-serialized messages).

:func:`write_run_bag` writes ``/barcodes`` every ``period`` s (b1 toggling,
every other one undetermined, plus a phase-end duplicate at one time),
``/ground_truth/poses`` (PoseArray, m) every second, the latched
``/ground_truth/arena`` GeoJSON, ``/controller/phase`` and optionally
encounter tags.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("rclpy")
pytest.importorskip("swarm_topo_msgs.msg")

from builtin_interfaces.msg import Time
from geometry_msgs.msg import Pose, PoseArray
from rclpy.serialization import serialize_message
from std_msgs.msg import String

from swarm_topo_msgs.msg import Barcode, ControllerPhase, EncounterTag, PersistenceInterval
from swarm_topo_ros.bag import BARCODE_TYPE, PHASE_TYPE, TAG_TYPE, BagWriter
from swarm_topo_ros.defaults import ROS
from swarm_topo_ros.sim.arena import load_arena
from swarm_topo_ros.sim.arena_generator import arena_to_geojson
from swarm_topo_ros.viz.run_data import POSE_ARRAY_TYPE, STRING_TYPE

LOG0 = 1_700_000_000_000_000_000  # wall-clock log time of the first message, ns


def stamp(t: float) -> Time:
    ns = int(round(t * 1e9))
    return Time(sec=ns // 10**9, nanosec=ns % 10**9)


def circle_positions(n: int, times: np.ndarray, radius: float = 180.0) -> np.ndarray:
    """(T, N, 2) mm: agents on a circle of ``radius`` mm around the origin (d2's hole), turning 6 deg/s."""
    a0 = np.linspace(0, 2 * np.pi, n, endpoint=False)
    a = a0[None, :] + np.radians(6.0) * np.asarray(times)[:, None]
    return np.stack([radius * np.cos(a), radius * np.sin(a)], axis=-1)


def barcode(t: float, betti: tuple[int, int], confident: bool, phase: str, motion: str,
            phase_end: bool = False) -> Barcode:
    m = Barcode()
    m.header.stamp = stamp(t)
    m.window_start, m.window_end = max(0.0, t - 30.0), t
    m.persistence_threshold, m.filtration_end = 2.0, 10.0
    bars = [(0, 0.0, math.inf)] + [(0, 0.0, 0.5 + 0.1 * k) for k in range(5)]
    bars += [(1, 1.0, 1.0 + 4.0 * (betti[1] > 0) + 0.1 * t)] + [(1, 2.0, 2.5)]
    m.intervals = [PersistenceInterval(dimension=d, birth=b, death=e) for d, b, e in bars]
    m.betti = list(betti)
    m.verdict = "confident" if confident else "undetermined"
    m.confidence = 0.8 if confident else 0.3
    m.phase, m.motion, m.phase_end = phase, motion, phase_end
    return m


def write_run_bag(path: Path, *, arena: str = "d2", n_agents: int = 12, t_end: float = 60.0,
                  period: float = 10.0, ground_truth: bool = True, arena_topic: bool = True,
                  tags: list[tuple[float, int, int]] = (), phases=(("I", "NM", 0.0, 30.0), ("II", "WF", 30.0, 60.0))
                  ) -> dict:
    """Write the bag; returns what went in: ``barcode_times`` (s, distinct), ``times``, ``positions`` (mm)."""
    msgs = []  # (log_ns, topic, type, message)

    def add(t: float, topic: str, typ: str, msg) -> None:
        msgs.append((LOG0 + int(round(t * 1e9)) + len(msgs), topic, typ, msg))

    if arena_topic:
        text = json.dumps(arena_to_geojson(load_arena(arena)))  # a GeoJSON Feature, as the emulator sends it
        add(0.0, ROS.ground_truth_arena_topic, STRING_TYPE, String(data=text))
    for k, (name, motion, t0, t1) in enumerate(phases):
        m = ControllerPhase(index=k, name=name, motion=motion, t_start=t0, t_end=t1)
        m.header.stamp = stamp(t0)
        add(t0, ROS.phase_topic, PHASE_TYPE, m)
    times = np.arange(0.0, t_end + 1e-9, 1.0)
    pos = circle_positions(n_agents, times)
    if ground_truth:
        for t, xy in zip(times, pos):
            pa = PoseArray()
            pa.header.stamp, pa.header.frame_id = stamp(float(t)), ROS.ground_truth_frame
            poses = []
            for x, y in xy / 1000.0:
                p = Pose()
                p.position.x, p.position.y = float(x), float(y)
                poses.append(p)
            pa.poses = poses
            add(float(t), ROS.ground_truth_topic, POSE_ARRAY_TYPE, pa)
    bts = []
    for k, t in enumerate(np.arange(period, t_end + 1e-9, period)):
        t = float(t)
        ph = next((p for p in phases if p[2] <= t - 1e-9 < p[3]), phases[-1])
        add(t, ROS.barcode_topic, BARCODE_TYPE, barcode(t, (1, k % 2), k % 2 == 0, ph[0], ph[1]))
        bts.append(t)
        if abs(t - ph[3]) < 1e-9:  # the phase-end barcode of the same time: this one is shown
            add(t, ROS.barcode_topic, BARCODE_TYPE, barcode(t, (1, 1), True, ph[0], ph[1], phase_end=True))
    for t, i, j in tags:
        add(t, ROS.tag_topic, TAG_TYPE, EncounterTag(stamp=stamp(t), observer=i, observed=j))
    msgs.sort(key=lambda m: m[0])
    with BagWriter(path) as w:
        for log_ns, topic, typ, msg in msgs:
            if not w.has_topic(topic):
                w.add_topic(topic, typ)
            w.write(topic, log_ns, serialize_message(msg))
    return {"barcode_times": bts, "times": times, "positions": pos}


def write_summary(run_dir: Path, **fields) -> Path:
    """A minimal ``summary.json`` of a launched run (what the animation reads from it)."""
    doc = {"scenario": "switching", "arena": "d2", "agents": 12, "seed": 3, "sim_time_s": 60.0,
           "parameters": {"dt_s": 0.1, "record": None, "extra": {}},
           "phases": [{"name": "I", "motion": "NM", "t_start": 0.0, "t_end": 30.0},
                      {"name": "II", "motion": "WF", "t_start": 30.0, "t_end": 60.0}]}
    doc.update(fields)
    run_dir.mkdir(parents=True, exist_ok=True)
    path = run_dir / "summary.json"
    path.write_text(json.dumps(doc))
    return path
