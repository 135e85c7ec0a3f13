"""The switching experiment in one process, without DDS: swarm -> events -> barcodes -> controller.

The same decisions as the ROS node graph, taken by the same protocol
objects (``swarm_topo_ros.protocol``): the barcode windows of the base
station (:class:`~swarm_topo_ros.protocol.barcode_schedule.BarcodeScheduler`),
the schedule controller's phase changes
(:class:`~swarm_topo_ros.protocol.schedule_follower.ScheduleFollower`) and the
adaptive controller's decisions
(:class:`~swarm_topo_ros.protocol.adaptive_loop.AdaptiveLoop`), computed
in-process so that many seeds can be compared quickly
(``bench/adaptive_vs_schedule.py``).  Sim time in s.
"""
from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

import numpy as np

from swarm_topo_ros.control.adaptive import AdaptiveParams
from swarm_topo_ros.control.map_description import describe_map, judge_map, map_matches
from swarm_topo_ros.control.phase_record import PhaseRecord, betti_pair, complex_pieces
from swarm_topo_ros.defaults import (
    ENCOUNTER,
    EXPLORED,
    INIT,
    MOTION,
    ROS,
    TABLE_II_PHASES,
    TOPOLOGY,
    Phase,
    TopologyParams,
)
from swarm_topo_ros.protocol.adaptive_loop import EXTEND, FINISH, AdaptiveLoop
from swarm_topo_ros.protocol.barcode_schedule import BarcodeJob, BarcodeScheduler, job_events_from
from swarm_topo_ros.protocol.estimator import InProcessEstimator
from swarm_topo_ros.protocol.schedule_follower import WAIT, ScheduleFollower
from swarm_topo_ros.sim.arena import Arena
from swarm_topo_ros.sim.encounters import EncounterDetector
from swarm_topo_ros.sim.explored import explored_truth
from swarm_topo_ros.sim.map_truth import map_truth
from swarm_topo_ros.sim.motion import Swarm
from swarm_topo_ros.timebase import TIME_TOL, seconds_to_ns
from swarm_topo_ros.topology.event_store import EventStore

__all__ = ["LoopResult", "PhaseRecord", "run_loop"]

_ADAPTIVE = AdaptiveParams()


@dataclass
class LoopResult:
    phases: list[PhaseRecord] = field(default_factory=list)
    map: dict = field(default_factory=dict)
    #: the final map against the whole arena's truth (``sim.map_truth.map_truth`` with every room covered)
    map_correct: bool = False
    #: the map the swarm could have made: the arena's truth restricted to the rooms it covered
    #: (evaluation only, from positions sampled every ``EXPLORED.sample_period`` s)
    explored_map: dict = field(default_factory=dict)
    #: the final map against ``explored_map``
    map_correct_explored: bool = False
    #: the same at the map's own stated hole resolution (``judge_map(..., stated=True)``)
    map_correct_stated: bool = False
    #: the final map's claims against ``explored_map``: kind -> right
    claims_right: dict = field(default_factory=dict)
    #: sim time (s) at which the map, as known then, first became correct and stayed so (None: never)
    t_map_correct: float | None = None
    #: sim time (s) at which the map first said it is confident (None: never)
    t_map_confident: float | None = None
    #: every periodic barcode of an adaptive run, in order: [t (s), motion, [beta_0, beta_1], verdict,
    #: threshold (s), window start (s), [reasons]] (empty for the schedule controller, which computes phase
    #: ends only); ``bench/barcode_precision.py`` reads them from a map study.  With ``run_loop(...,
    #: judge_windows=True)`` each also ends with what the swarm covered in its window (evaluation only,
    #: :func:`~swarm_topo_ros.sim.explored.explored_truth`): [[beta_0, beta_1], [fewest, most] holes a
    #: correct estimate may report, right, [resolved, all] of those holes that hold an arena hole, and the
    #: diameter (mm) of the largest arena hole each of them holds (both None under WF)]
    barcodes: list[list] = field(default_factory=list)
    sim_time: float = 0.0
    wall_time: float = 0.0


def _barcode(estimator: InProcessEstimator, events: EventStore, job: BarcodeJob, topology: TopologyParams,
             seed: int):
    """The base station's barcode for ``job``: (estimate, events in its window, window length in s)."""
    est = estimator.estimate(events.events(job_events_from(job, topology), job.t_end), job, topology, seed,
                             events.agent_labels(job.t_end))
    return est, int(est.n_events_window), float(est.window[1] - est.window[0])


def _flush(events: EventStore, pending: list[tuple[int, np.ndarray]]) -> None:
    """Add the encounters of the steps in ``pending`` (time ns, (k, 2) agent pairs) to ``events`` in one
    call, and empty it: the store is read only at barcodes, and one call per step cost about 40 us."""
    if pending:
        pairs = np.concatenate([p for _, p in pending])
        events.add(np.repeat([t for t, _ in pending], [len(p) for _, p in pending]), pairs[:, 0], pairs[:, 1])
        pending.clear()


def _judge_windows(arena: Arena, frames: np.ndarray, period: float, barcodes: list[list]) -> None:
    """Append to each barcode record the explored truth of its window: ``frames`` (T, N, 2) mm, one every
    ``period`` s from t = 0."""
    times = np.arange(len(frames)) * period
    for b in barcodes:
        ex = explored_truth(arena, times, frames, b[1], (b[5], b[0]))
        b.append([list(ex.betti), list(ex.b1_range), bool(ex.matches(b[2])),
                  None if ex.obstacle_holes is None else list(ex.obstacle_holes), ex.obstacle_diameters])


def _publish(barcodes: BarcodeScheduler, index: int, ph: Phase, t: float, finished: bool = False) -> BarcodeJob | None:
    """What the controller's phase message at sim time ``t`` (s) tells the base station; returns the
    phase-end barcode of the phase it closes, if any."""
    return barcodes.on_phase(index, ph.name, ph.motion, ph.t_start, ph.t_end, finished, t)


def run_loop(arena: Arena, n_agents: int, *, controller: str = "schedule",
             schedule: tuple[Phase, ...] = TABLE_II_PHASES, adaptive: AdaptiveParams = _ADAPTIVE,
             topology: TopologyParams = TOPOLOGY, barcode_period: float = ROS.barcode_period,
             seed: int = 0, judge_windows: bool = False) -> LoopResult:
    """Run the switching experiment with ``controller`` = ``schedule`` or ``adaptive``; ``judge_windows``:
    judge every periodic barcode against what the swarm covered in its own window (after the run)."""
    tic = time.perf_counter()
    loop = AdaptiveLoop(adaptive, barcode_period) if controller == "adaptive" else None
    sched = tuple(schedule)
    follower = None if loop else ScheduleFollower(sched, TIME_TOL)
    barcodes = BarcodeScheduler(barcode_period, topology)
    index, phase = (loop.index, loop.phase) if loop else (0, sched[0])
    _publish(barcodes, index, phase, 0.0)
    swarm = Swarm(arena, n_agents, dataclasses.replace(MOTION, tau_exit=phase.tau_exit), INIT, seed=seed)
    det = EncounterDetector(n_agents, ENCOUNTER)
    det.update(swarm.t, swarm.pos)
    events = EventStore()  # the base station's windowed store
    estimator = InProcessEstimator()
    res = LoopResult()
    regions, _ = arena.map_regions()  # once: the opening is costly
    truth_map = map_truth(arena, None, regions=regions)
    history: list[PhaseRecord] = []
    stride = int(round(barcode_period / MOTION.dt))
    step = 0
    sample = max(1, int(round(EXPLORED.sample_period / MOTION.dt)))
    frames = [swarm.pos.astype(np.float32)]
    pending: list[tuple[int, np.ndarray]] = []  # (time ns, (k, 2) pairs) of the steps since the last barcode
    while True:
        swarm.step()
        step += 1
        if step % sample == 0:
            frames.append(swarm.pos.astype(np.float32))
        new = det.update(swarm.t, swarm.pos)
        if new.size:
            pending.append((seconds_to_ns(swarm.t), new))
        t = swarm.t
        if loop is not None:
            if step % stride:
                continue
            _flush(events, pending)
            est, n_ev, win = _barcode(estimator, events, barcodes.periodic_job(t), topology, seed)
            res.barcodes.append([round(t, 6), loop.phase.motion, [int(b) for b in est.betti], est.verdict,
                                 float(est.threshold), round(float(est.window[0]), 6), list(est.reasons)])
            decision = loop.decide(t, tuple(est.betti), n_ev, win, est.verdict, float(est.threshold),
                                   est.previous_betti, complex_pieces(est.barcode.h0[:, 1]))
            if decision.kind == EXTEND:
                _publish(barcodes, decision.index, decision.phase, t)
                continue
            assert decision.ended is not None  # a phase ends on SWITCH and FINISH
            record, done = decision.ended, decision.kind == FINISH
            if done:
                _publish(barcodes, index, decision.phase, t, finished=True)
        else:
            assert follower is not None
            follow = follower.step(t, index)
            if follow.kind == WAIT:
                continue
            _flush(events, pending)
            done = follow.index is None
            nxt_index = index if follow.index is None else follow.index
            nxt = sched[nxt_index]
            # the next phase's message (or the finished one) closes this phase: its phase-end barcode
            job = _publish(barcodes, nxt_index, nxt, t, finished=done)
            assert job is not None
            est, n_ev, _ = _barcode(estimator, events, job, topology, seed)
            record = PhaseRecord(name=phase.name, motion=phase.motion, t_start=phase.t_start, t_end=t,
                                 betti=tuple(est.betti), n_events=n_ev, verdict=est.verdict,
                                 threshold=float(est.threshold), previous_betti=betti_pair(est.previous_betti))
        res.phases.append(record)
        history.append(record)
        now = describe_map(history)
        ok = map_matches(now, truth_map)
        if now.confident and res.t_map_confident is None:
            res.t_map_confident = t
        if ok and res.t_map_correct is None:
            res.t_map_correct = t
        elif not ok:
            res.t_map_correct = None
        if done:
            break
        if loop is not None:
            index, phase = decision.index, decision.phase
            _publish(barcodes, index, phase, t)
        else:
            index, phase = nxt_index, nxt
        swarm.set_tau_exit(slice(None), phase.tau_exit)
    m = describe_map(history)
    res.map = m.to_dict()
    res.map_correct = map_matches(m, truth_map)
    res.explored_map = map_truth(arena, np.asarray(frames), regions=regions)
    res.map_correct_explored = map_matches(m, res.explored_map)
    res.map_correct_stated = map_matches(m, res.explored_map, stated=True)
    res.claims_right = judge_map(m, res.explored_map)
    if judge_windows:
        _judge_windows(arena, np.asarray(frames), sample * MOTION.dt, res.barcodes)
    res.sim_time = swarm.t
    res.wall_time = time.perf_counter() - tic
    return res
