"""The switching experiment in one process, without DDS: swarm -> events -> barcodes -> controller.

The same decisions as the ROS node graph (the base station's barcodes every
``barcode_period`` s over the current phase's window, the controller's
switches at barcode times), computed in-process so that many seeds can be
compared quickly (``bench/adaptive_vs_schedule.py``).  Both a fixed schedule
and the :class:`~swarm_topo_ros.control.adaptive.AdaptivePolicy` run here.
"""
from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

import numpy as np

from swarm_topo_ros.control.adaptive import AdaptiveParams, AdaptivePolicy, Observation
from swarm_topo_ros.control.map_description import PhaseBetti, describe_map, map_matches
from swarm_topo_ros.defaults import (ENCOUNTER, EXPLORED, INIT, MOTION, ROS, TABLE_II_PHASES, TOPOLOGY, Phase,
                                     TopologyParams)
from swarm_topo_ros.sim.arena import Arena
from swarm_topo_ros.sim.encounters import EncounterDetector
from swarm_topo_ros.sim.explored import visited_regions
from swarm_topo_ros.sim.motion import Swarm
from swarm_topo_ros.topology.event_store import EventStore, seconds_to_ns
from swarm_topo_ros.topology.pipeline import estimate, events_needed_from
from swarm_topo_ros.topology.significance import CONFIDENT


@dataclass
class PhaseRecord:
    """One phase as it ran: name, motion, [t_start, t_end] s, final Betti numbers, events in it, verdict."""

    name: str
    motion: str
    t_start: float
    t_end: float
    betti: tuple[int, int]
    n_events: int
    verdict: str = CONFIDENT

    def to_dict(self) -> dict:
        return dataclasses.asdict(self) | {"betti": list(self.betti)}


@dataclass
class LoopResult:
    phases: list[PhaseRecord] = field(default_factory=list)
    map: dict = field(default_factory=dict)
    #: the final map against the whole arena's map (``Arena.truth_map``)
    map_correct: bool = False
    #: the map the swarm could have made: the arena's map restricted to the regions an agent entered
    #: (evaluation only, from positions sampled every ``EXPLORED.sample_period`` s)
    explored_map: dict = field(default_factory=dict)
    #: the final map against ``explored_map``
    map_correct_explored: bool = False
    #: sim time (s) at which the map, as known then, first became correct and stayed so (None: never)
    t_map_correct: float | None = None
    sim_time: float = 0.0
    wall_time: float = 0.0


def phase_estimate(events: EventStore, t_start: float, t: float, params: TopologyParams, seed: int,
                   motion: str | None = None):
    """The barcode at ``t`` within the phase's window [max(t_start, t - window), t] (confirmed inside the phase).

    Returns (estimate, events in the window it used, that window's length in s): what
    the barcode message carries (``n_events_window``, ``window_end - window_start``).
    """
    t0 = t_start if params.window is None else max(t_start, t - params.window)
    ev = events.events(events_needed_from(t0, t, t_start, params), t)
    p = dataclasses.replace(params, window=t - t0)
    est = estimate(ev, p, t_end=t, seed=seed, t_min=t_start, motion=motion)
    return est, int(est.n_events_window), float(est.window[1] - est.window[0])


def run_loop(arena: Arena, n_agents: int, *, controller: str = "schedule",
             schedule: tuple[Phase, ...] = TABLE_II_PHASES, adaptive: AdaptiveParams = AdaptiveParams(),
             topology: TopologyParams = TOPOLOGY, barcode_period: float = ROS.barcode_period,
             seed: int = 0) -> LoopResult:
    """Run the switching experiment with ``controller`` = ``schedule`` or ``adaptive``."""
    tic = time.perf_counter()
    policy = AdaptivePolicy(adaptive) if controller == "adaptive" else None
    sched = list(schedule)
    first_tau = policy.tau_exit if policy else sched[0].tau_exit
    swarm = Swarm(arena, n_agents, dataclasses.replace(MOTION, tau_exit=first_tau), INIT, seed=seed)
    det = EncounterDetector(n_agents, ENCOUNTER)
    det.update(swarm.t, swarm.pos)
    events = EventStore()  # the base station's windowed store
    res = LoopResult()
    truth_map = arena.truth_map()
    history: list[PhaseBetti] = []
    stride = int(round(barcode_period / MOTION.dt))
    phase_i, phase_start = 0, 0.0
    end = adaptive.max_duration if policy else sched[-1].t_end
    step = 0
    sample = max(1, int(round(EXPLORED.sample_period / MOTION.dt)))
    regions, _ = arena.map_regions()  # once: the opening is costly
    visited = visited_regions(regions, swarm.pos)
    while True:
        swarm.step()
        step += 1
        if step % sample == 0:
            visited = visited_regions(regions, swarm.pos, visited)
        new = det.update(swarm.t, swarm.pos)
        if new.size:
            events.add(np.full(len(new), seconds_to_ns(swarm.t)), new[:, 0], new[:, 1])
        t = swarm.t
        if step % stride and not (policy is None and abs(t - sched[phase_i].t_end) < 1e-9):
            continue
        ends = False
        if policy is None:
            ends = t >= sched[phase_i].t_end - 1e-9
            est = None
        else:
            est, n_ev, win = phase_estimate(events, phase_start, t, topology, seed, policy.motion())
            ends = policy.observe(Observation(t, est.betti, n_ev, win, est.verdict == CONFIDENT))
        if not ends:
            continue
        motion = policy.motion() if policy else sched[phase_i].motion
        if est is None:
            est, n_ev, _ = phase_estimate(events, phase_start, t, topology, seed, motion)
        name = sched[phase_i].name if policy is None else f"{phase_i + 1}"
        res.phases.append(PhaseRecord(name, motion, phase_start, t, tuple(est.betti), n_ev, est.verdict))
        history.append(PhaseBetti(motion, tuple(est.betti), t, est.verdict == CONFIDENT))
        ok = map_matches(describe_map(history), truth_map)
        if ok and res.t_map_correct is None:
            res.t_map_correct = t
        elif not ok:
            res.t_map_correct = None
        if policy is not None:
            done = policy.end_phase(t, est.betti, est.verdict == CONFIDENT)
        else:
            done = phase_i == len(sched) - 1
        if done or t >= end - 1e-9:
            break
        phase_i += 1
        phase_start = t
        swarm.set_tau_exit(slice(None), policy.tau_exit if policy else sched[phase_i].tau_exit)
    m = describe_map(history)
    res.map = m.to_dict()
    res.map_correct = map_matches(m, truth_map)
    res.explored_map = arena.truth_map(visited=visited)
    res.map_correct_explored = map_matches(m, res.explored_map)
    res.sim_time = swarm.t
    res.wall_time = time.perf_counter() - tic
    return res
