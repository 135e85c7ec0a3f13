"""Run a swarm offline (no ROS): the events it produces and, optionally, its trajectories."""
from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np

from swarm_topo_ros.defaults import (
    ENCOUNTER,
    INIT,
    MOTION,
    MOTION_TAU_EXIT,
    EncounterParams,
    InitParams,
    MotionParams,
    Phase,
)
from swarm_topo_ros.events import Events
from swarm_topo_ros.sim.arena import Arena
from swarm_topo_ros.sim.encounters import EncounterDetector
from swarm_topo_ros.sim.motion import Swarm


@dataclass
class SimResult:
    """Output of :func:`simulate`.

    Attributes:
        events: the encounter events (t in s, agent ids).
        times: (T,) times of the recorded frames, s.
        frames: (T, N, 2) positions at those times, mm (empty if not recorded).
        wall_time: wall-clock seconds the run took.
        n_steps: steps simulated.
        event_xy: (n_events, 2) midpoint of each event's two agents, mm
            (ground truth for figures only: the mapper never sees it).
    """

    events: Events
    times: np.ndarray
    frames: np.ndarray
    wall_time: float
    n_steps: int
    event_xy: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    phases: list[Phase] = field(default_factory=list)


def simulate(arena: Arena, n_agents: int, duration: float, motion: str | None = "NM", *,
             phases: list[Phase] | tuple[Phase, ...] | None = None, seed: int = 0,
             params: MotionParams = MOTION, encounter: EncounterParams = ENCOUNTER,
             init: InitParams = INIT, start: tuple[float, float] | None = None,
             record_every: float | None = None) -> SimResult:
    """Simulate ``duration`` seconds and collect the encounter events.

    Args:
        arena: where the agents move.
        n_agents: number of agents.
        duration: simulated time, s.
        motion: ``NM``, ``WF`` or ``RW`` for the whole run (ignored if ``phases``).
        phases: a switching schedule; tau_exit of every agent is set to the
            phase's value at its ``t_start``.
        seed: seeds placement, motion and everything random.
        record_every: keep positions every this many seconds (None: none).
    """
    sched = sorted(phases or [], key=lambda p: p.t_start)
    tau0 = sched[0].tau_exit if sched else MOTION_TAU_EXIT[motion or "NM"]
    swarm = Swarm(arena, n_agents, replace(params, tau_exit=tau0), init, seed=seed, start=start)
    det = EncounterDetector(n_agents, encounter)
    n_steps = int(round(duration / params.dt))
    rec_stride = max(1, int(round(record_every / params.dt))) if record_every else 0
    times, frames = [], []
    ts, ii, jj, xy = [], [], [], []
    switch = [(int(round(p.t_start / params.dt)), p.tau_exit) for p in sched[1:]]
    t0 = time.perf_counter()
    det.update(swarm.t, swarm.pos)
    if rec_stride:
        times.append(swarm.t)
        frames.append(swarm.pos.copy())
    for k in range(1, n_steps + 1):
        swarm.step()
        while switch and switch[0][0] <= k:
            swarm.set_tau_exit(slice(None), switch.pop(0)[1])
        new = det.update(swarm.t, swarm.pos)
        if new.size:
            ts.append(np.full(len(new), swarm.t))
            ii.append(new[:, 0])
            jj.append(new[:, 1])
            xy.append(0.5 * (swarm.pos[new[:, 0]] + swarm.pos[new[:, 1]]))
        if rec_stride and k % rec_stride == 0:
            times.append(swarm.t)
            frames.append(swarm.pos.copy())
    wall = time.perf_counter() - t0
    if ts:
        events = Events.from_arrays(np.concatenate(ts), np.concatenate(ii), np.concatenate(jj))
    else:
        events = Events.empty()
    fr = np.asarray(frames) if frames else np.zeros((0, n_agents, 2))
    return SimResult(events=events, times=np.asarray(times), frames=fr, wall_time=wall, n_steps=n_steps,
                     event_xy=np.concatenate(xy) if xy else np.zeros((0, 2)), phases=list(sched))
