"""What the animated run draws, read from a run directory or a bag (pure: no rclpy).

A run directory (``swarm-topo run --out DIR``) holds ``summary.json`` and,
when the run was recorded, a rosbag2 bag: the one ``summary.json`` names
(``parameters.record``), else the one bag directory inside DIR.  A bag
directory (or its ``.mcap``) may be given instead; its ``summary.json`` is
then looked for inside it and beside it.  From the bag:

- ``/barcodes`` (``swarm_topo_msgs/Barcode``): one :class:`BarcodeSample`
  per distinct stamp (sim time), i.e. one frame per barcode period plus the
  phase ends; when a periodic and a phase-end barcode share a stamp, the
  phase-end one is shown;
- ``/ground_truth/poses`` (``geometry_msgs/PoseArray``, m, stamp = sim
  time): the positions, in mm (recorded by ``swarm-topo run --ground-truth``);
- ``/ground_truth/arena`` (``std_msgs/String``, latched, GeoJSON in mm): the
  arena, else ``summary.json``'s ``arena`` (a built-in name or a file);
- ``/controller/phase``: the phases to shade when there is no ``summary.json``.

Without ground-truth poses (or when asked to) the positions are
re-simulated with the core simulator (:func:`swarm_topo_ros.sim.run.simulate`)
from ``summary.json``: arena, agents, seed, time step and the phases as they
ran (motion, t_start, t_end).  The emulator steps the same
:class:`~swarm_topo_ros.sim.motion.Swarm` with the same seed and applies each
switch between the same two steps, so the re-simulation should be the run
itself; :func:`load_run` checks that against the bag's encounter tags (same
events at the same times) and says in the title whether it is.
"""
from __future__ import annotations

import dataclasses
import json
import math
import tempfile
from pathlib import Path

import numpy as np

from swarm_topo_ros.bag import BARCODE_TYPE, Bag, BagError, open_bag, read_events, read_phases
from swarm_topo_ros.bag.decode import deserialize
from swarm_topo_ros.defaults import MOTION, MOTION_TAU_EXIT, ROS, Phase
from swarm_topo_ros.sim.arena import Arena, ArenaError, load_arena, load_arena_file
from swarm_topo_ros.timebase import MATCH_TOL, stamp_to_seconds
from swarm_topo_ros.viz.animation import BarcodeSample, RunFrames

__all__ = ["RunDataError", "find_run", "read_barcodes", "read_ground_truth", "read_arena", "summary_phases",
           "resimulate", "compare_events", "load_run", "POSE_ARRAY_TYPE", "STRING_TYPE"]

POSE_ARRAY_TYPE = "geometry_msgs/msg/PoseArray"
STRING_TYPE = "std_msgs/msg/String"
#: mm per m: ground-truth poses are in m (ROS), the simulator and the figure in mm.
MM_PER_M = 1000.0
#: Position samples of a re-simulation every this many s of sim time (rounded to the time step).
RESIM_SAMPLE_PERIOD = 1.0


class RunDataError(ValueError):
    """The input is not a run directory or bag the animation can use; the message names the path and the cause."""


def _stamp(msg_stamp) -> float:
    return stamp_to_seconds(int(msg_stamp.sec), int(msg_stamp.nanosec))


def _is_bag_dir(p: Path) -> bool:
    return p.is_dir() and ((p / "metadata.yaml").is_file() or any(p.glob("*.mcap")))


def _read_summary(path: Path) -> dict:
    try:
        doc = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise RunDataError(f"{path}: not a readable summary.json ({exc.__class__.__name__}: {exc})") from None
    if not isinstance(doc, dict):
        raise RunDataError(f"{path}: not a run summary (expected a JSON object)")
    return doc


def find_run(path: str | Path) -> tuple[Path | None, dict | None, Path | None]:
    """``(bag directory or None, summary or None, summary path or None)`` of a run directory, bag or ``.mcap``.

    Raises :class:`RunDataError` if ``path`` does not exist or is neither.
    """
    p = Path(path)
    if not p.exists():
        raise RunDataError(f"{p}: no such run directory or bag")
    if p.is_file():
        if p.suffix != ".mcap":
            raise RunDataError(f"{p}: not a run directory or bag (give the directory of 'swarm-topo run --out', "
                               "a bag directory or its .mcap file)")
        p = p.parent
    if _is_bag_dir(p):
        for cand in (p / "summary.json", p.parent / "summary.json"):
            if cand.is_file():
                return p, _read_summary(cand), cand
        return p, None, None
    summary_path = p / "summary.json"
    summary = _read_summary(summary_path) if summary_path.is_file() else None
    bag = None
    record = ((summary or {}).get("parameters") or {}).get("record")
    if record:
        for cand in (Path(record), p / Path(record).name):
            if _is_bag_dir(cand):
                bag = cand
                break
    if bag is None:
        inside = sorted(d for d in p.iterdir() if _is_bag_dir(d))
        if len(inside) > 1:
            raise RunDataError(f"{p}: holds several bags ({', '.join(d.name for d in inside)}): give one of them")
        bag = inside[0] if inside else None
    if summary is None and bag is None:
        raise RunDataError(f"{p}: not a run directory (no summary.json) nor a bag (no metadata.yaml or .mcap file)")
    return bag, summary, summary_path if summary is not None else None


def read_barcodes(bag: Bag) -> list[BarcodeSample]:
    """One :class:`BarcodeSample` per distinct stamp of ``/barcodes``, sorted by time (phase-end wins a tie)."""
    bag.require(ROS.barcode_topic, BARCODE_TYPE)
    by_t: dict[float, tuple[bool, BarcodeSample]] = {}
    for _topic, _log_ns, data in bag.messages([ROS.barcode_topic]):
        m = deserialize(data, BARCODE_TYPE)
        t = _stamp(m.header.stamp)
        betti = [int(b) for b in m.betti][:2]
        betti += [0] * (2 - len(betti))
        bars = np.array([[iv.dimension, iv.birth, iv.death] for iv in m.intervals], dtype=float).reshape(-1, 3)
        s = BarcodeSample(t=t, betti=(betti[0], betti[1]), verdict=str(m.verdict), confidence=float(m.confidence),
                          phase=str(m.phase), motion=str(m.motion), bars=bars,
                          persistence_threshold=float(m.persistence_threshold),
                          filtration_end=float(m.filtration_end),
                          window=(float(m.window_start), float(m.window_end)))
        key = round(t, 6)
        if key not in by_t or bool(m.phase_end) or not by_t[key][0]:
            by_t[key] = (bool(m.phase_end), s)
    return [s for _k, (_pe, s) in sorted(by_t.items())]


def read_ground_truth(bag: Bag) -> tuple[np.ndarray, np.ndarray] | None:
    """``(times (T,) s, positions (T, N, 2) mm)`` of ``/ground_truth/poses``, by time; None if the topic is absent."""
    topic = ROS.ground_truth_topic
    if topic not in bag.topics:
        return None
    bag.require(topic, POSE_ARRAY_TYPE)
    samples: dict[float, np.ndarray] = {}
    for _topic, _log_ns, data in bag.messages([topic]):
        m = deserialize(data, POSE_ARRAY_TYPE)
        xy = np.array([[p.position.x, p.position.y] for p in m.poses], dtype=float).reshape(-1, 2)
        samples[_stamp(m.header.stamp)] = xy * MM_PER_M
    if not samples:
        return None
    sizes = {v.shape[0] for v in samples.values()}
    if len(sizes) != 1:
        raise RunDataError(f"{bag.path}: {topic} messages hold different numbers of poses ({sorted(sizes)})")
    times = np.array(sorted(samples))
    return times, np.stack([samples[t] for t in times])


def _arena_name(geojson: str, summary: dict | None) -> str:
    """The name a GeoJSON Feature's properties give (as the emulator publishes it), else the summary's arena."""
    try:
        name = (json.loads(geojson).get("properties") or {}).get("name")
    except (ValueError, AttributeError):
        name = None
    if not name:
        spec = (summary or {}).get("arena")
        name = Path(spec).stem if isinstance(spec, str) and spec else "arena"
    return str(name)


def read_arena(bag: Bag | None, summary: dict | None, override: str | None = None) -> Arena:
    """``override`` (d1/d2/d3 or a file), else the bag's ``/ground_truth/arena``, else ``summary.json``'s ``arena``."""
    try:
        if override is not None:
            return load_arena(override)
        topic = ROS.ground_truth_arena_topic
        if bag is not None and topic in bag.topics:
            bag.require(topic, STRING_TYPE)
            texts = [deserialize(d, STRING_TYPE).data for _t, _ns, d in bag.messages([topic])]
            if texts:
                with tempfile.TemporaryDirectory() as tmp:  # the file loader: exactly the formats --arena takes
                    f = Path(tmp) / "arena.geojson"
                    f.write_text(texts[-1])
                    arena = load_arena_file(f)
                return dataclasses.replace(arena, name=_arena_name(texts[-1], summary), source=f"{bag.path}:{topic}")
        if summary is not None and summary.get("arena"):
            return load_arena(summary["arena"])
    except ArenaError as exc:
        raise RunDataError(str(exc)) from None
    raise RunDataError(f"{bag.path if bag else '?'}: no {ROS.ground_truth_arena_topic} in the bag and no summary.json "
                       "naming the arena: give --arena")


def _seconds(v) -> float:
    return float(v)  # summary.json writes infinities as "inf", which float() reads


def summary_phases(summary: dict) -> list[Phase]:
    """The phases of ``summary.json`` as they ran (name, motion, t_start, t_end s)."""
    out = []
    for p in summary.get("phases") or []:
        try:
            out.append(Phase(str(p["name"]), str(p["motion"]), _seconds(p["t_start"]), _seconds(p["t_end"])))
        except (KeyError, TypeError, ValueError) as exc:
            raise RunDataError(f"summary.json: a phase without name / motion / t_start / t_end ({exc})") from None
    return out


def _bag_phases(bag: Bag) -> list[Phase]:
    """The phases the controller published (the last message of each index), s."""
    last: dict[int, Phase] = {}
    for m in read_phases(bag):
        if not m.finished:
            last[int(m.index)] = Phase(str(m.name), str(m.motion), float(m.t_start), float(m.t_end))
    return [last[k] for k in sorted(last)]


def resimulate(summary: dict, arena: Arena, t_until: float):
    """Re-run the swarm of ``summary.json`` with the core simulator up to ``t_until`` s (at least its sim time).

    Returns the :class:`~swarm_topo_ros.sim.run.SimResult` with positions every
    :data:`RESIM_SAMPLE_PERIOD` s (rounded to the time step) and its events.
    """
    from swarm_topo_ros.defaults import INIT
    from swarm_topo_ros.sim.run import simulate

    phases = summary_phases(summary)
    bad = [p.motion for p in phases if p.motion not in MOTION_TAU_EXIT]
    if not phases or bad:
        raise RunDataError("summary.json: cannot re-simulate without phases of known motion "
                           f"({', '.join(MOTION_TAU_EXIT)}), got {[p.motion for p in phases]}")
    try:
        agents, seed = int(summary["agents"]), int(summary["seed"])
    except (KeyError, TypeError, ValueError):
        raise RunDataError("summary.json: no agents / seed to re-simulate the run") from None
    params = summary.get("parameters") or {}
    dt = float(params.get("dt_s") or MOTION.dt)
    init = (params.get("extra") or {}).get("emulator", {}).get("init", INIT.mode)
    end = max(float(t_until), float(summary.get("sim_time_s") or 0.0))
    duration = round(max(1, math.ceil(end / dt - MATCH_TOL)) * dt, 9)
    every = max(1, round(RESIM_SAMPLE_PERIOD / dt)) * dt
    return simulate(arena, agents, duration, phases=phases, seed=seed, params=dataclasses.replace(MOTION, dt=dt),
                    init=dataclasses.replace(INIT, mode=init), record_every=every)


def compare_events(sim_events, bag: Bag, t_max: float) -> tuple[bool | None, str]:
    """Whether the re-simulated events up to ``t_max`` s are the bag's (None if the bag has no tags), and why."""
    if not bag.tag_topics:
        return None, "no encounter tags in the bag to check it against"
    rec = read_events(bag)
    keys = []
    for ev in (sim_events.canonical(), rec):
        on = ev.t <= t_max + MATCH_TOL
        keys.append(set(zip(np.round(ev.t[on] * 1e6).astype(np.int64).tolist(), ev.a[on].tolist(), ev.b[on].tolist())))
    sim, got = keys
    if sim == got:
        return True, f"reproduces the run's {len(got)} recorded encounter events exactly"
    return False, (f"the re-simulation gives {len(sim)} encounter events, the bag {len(got)}, "
                   f"{len(sim & got)} in common")


def load_run(path: str | Path, *, simulate: bool = False, arena: str | None = None) -> tuple[RunFrames, dict]:
    """Everything to animate the run at ``path`` (run directory, bag or ``.mcap``) and a report of where it came from.

    ``simulate``: re-simulate the positions even when the bag has ground-truth
    poses.  ``arena``: an arena (d1/d2/d3 or file) instead of the run's.
    The report (JSON-native): ``bag``, ``summary``, ``positions``
    (``recorded`` / ``re-simulated``), ``reproduced`` (True / False / None =
    not checked), ``check`` (text), ``frames``.

    Raises :class:`RunDataError` (a bad path, no bag, no barcode, nothing to take positions from).
    """
    bag_dir, summary, summary_path = find_run(path)
    if bag_dir is None:
        raise RunDataError(f"{path}: no bag in the run directory: the animation needs the run's /barcodes (run "
                           "'swarm-topo run' with --record BAGDIR, or --ground-truth)")
    try:
        bag = open_bag(bag_dir)
        barcodes = read_barcodes(bag)
        gt = None if simulate else read_ground_truth(bag)
        phases = summary_phases(summary) if summary is not None else _bag_phases(bag)
    except BagError as exc:
        raise RunDataError(str(exc)) from None
    if not barcodes:
        raise RunDataError(f"{bag.path}: no message on {ROS.barcode_topic}: nothing to animate")
    the_arena = read_arena(bag, summary, arena)
    report = {"bag": str(bag.path), "summary": None if summary_path is None else str(summary_path),
              "reproduced": None, "check": "", "frames": len(barcodes)}
    if gt is not None:
        times, positions = gt
        source = f"positions recorded ({ROS.ground_truth_topic})"
        report["positions"] = "recorded"
    else:
        if summary is None:
            raise RunDataError(f"{bag.path}: no {ROS.ground_truth_topic} in the bag and no summary.json beside it to "
                               "re-simulate the swarm from (give the run directory, or run with --ground-truth)")
        res = resimulate(summary, the_arena, barcodes[-1].t)
        times, positions = res.times, res.frames
        ok, why = compare_events(res.events, bag, min(float(res.times[-1]), barcodes[-1].t))
        report.update(positions="re-simulated", reproduced=ok, check=why)
        seed = summary.get("seed")
        if ok:
            source = f"positions re-simulated from seed {seed} and the run's schedule ({why})"
        elif ok is None:
            source = f"positions re-simulated, not recorded (seed {seed}; {why})"
        else:
            source = f"positions re-simulated, not recorded: they differ from the run ({why})"
    n = positions.shape[1]
    what = (f"{summary.get('scenario', 'run')} on {the_arena.name}, {n} agents, seed {summary.get('seed')}"
            if summary else f"{bag.path.name} on {the_arena.name}, {n} agents")
    frames = RunFrames(arena=the_arena, barcodes=barcodes, times=times, positions=positions, phases=phases,
                       title=f"{what}: {source}")
    return frames, report
