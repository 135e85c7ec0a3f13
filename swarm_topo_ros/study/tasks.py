"""The study plan and its worker function.

One :class:`SimTask` is one simulation (scenario, agents, seed) and every
topology setting to estimate on it, so settings that change only topology
parameters share the simulation.  :func:`run_task` is pure (no rclpy, no
files, no globals): the same task gives the same Betti numbers in this
process, in a pool worker or on a Dask worker.

A sweep axis with one value only sets the base value; with two or more values
it is swept, one axis at a time, with every other axis at its base value.
"""
from __future__ import annotations

import dataclasses
import os
import socket
import time
from dataclasses import dataclass, field

from swarm_topo_ros import defaults
from swarm_topo_ros.defaults import EncounterParams, InitParams, MotionParams, TopologyParams

from .scenarios import StudyScenario

#: The sweep axes: the number of agents (a simulation parameter) and the
#: topology parameters n_events, n_landmarks, nu and window (s; None = all).
AXES = ("agents", "n_events", "n_landmarks", "nu", "window")
TOPOLOGY_AXES = AXES[1:]


@dataclass(frozen=True)
class SimTask:
    """One simulation and the topology settings estimated on it."""

    task_id: int
    scenario: StudyScenario
    agents: int
    seed: int
    settings: tuple[TopologyParams, ...]
    motion: MotionParams
    encounter: EncounterParams
    init: InitParams

    @property
    def label(self) -> str:
        return f"{self.scenario.name} agents={self.agents} seed={self.seed}"


@dataclass
class StudyPlan:
    """What a study runs.

    Attributes:
        scenarios: the scenarios, in order.
        seeds: the seeds (each one simulation per scenario and agents value).
        base_agents: scenario name -> agents at the base setting.
        base_topology: the topology parameters at the base setting.
        sweeps: axis -> values, only for swept axes (two or more values).
        tasks: the simulations to run.
    """

    scenarios: list[StudyScenario]
    seeds: list[int]
    base_agents: dict[str, int]
    base_topology: TopologyParams
    sweeps: dict[str, list]
    tasks: list[SimTask] = field(default_factory=list)

    @property
    def n_estimates(self) -> int:
        return sum(len(t.settings) * len(t.scenario.phases) for t in self.tasks)


def make_plan(scenarios: list[StudyScenario], seeds: list[int], axes: dict[str, list] | None = None,
              topology: TopologyParams | None = None, motion: MotionParams | None = None,
              encounter: EncounterParams | None = None, init: InitParams | None = None) -> StudyPlan:
    """Expand scenarios x seeds x sweeps into simulation tasks.

    Args:
        scenarios: what to simulate.
        seeds: simulation (and estimate) seeds.
        axes: axis name (see :data:`AXES`) -> list of values.  One value sets
            the base; two or more are swept.  Missing axes stay at the base.
        topology, motion, encounter, init: base parameters (default: the
            values in :mod:`swarm_topo_ros.defaults` at call time).
    """
    axes = {k: list(v) for k, v in (axes or {}).items() if v is not None and len(v) > 0}
    unknown = set(axes) - set(AXES)
    if unknown:
        raise ValueError(f"unknown sweep axes {sorted(unknown)} (choose from {', '.join(AXES)})")
    topology = topology if topology is not None else defaults.TOPOLOGY
    motion = motion if motion is not None else defaults.MOTION
    encounter = encounter if encounter is not None else defaults.ENCOUNTER
    init = init if init is not None else defaults.INIT
    base_over = {k: v[0] for k, v in axes.items() if len(v) == 1}
    sweeps = {k: v for k, v in axes.items() if len(v) > 1}
    base_topo = dataclasses.replace(topology, **{k: v for k, v in base_over.items() if k in TOPOLOGY_AXES})
    base_agents = {s.name: int(base_over.get("agents", s.agents)) for s in scenarios}

    # topology settings to estimate at the base number of agents (base first, no duplicates)
    settings = [base_topo]
    for axis in TOPOLOGY_AXES:
        for v in sweeps.get(axis, []):
            p = dataclasses.replace(base_topo, **{axis: v})
            if p not in settings:
                settings.append(p)
    plan = StudyPlan(list(scenarios), list(seeds), base_agents, base_topo, sweeps)
    tid = 0
    for sc in scenarios:
        agents_list = [base_agents[sc.name]] + [int(a) for a in sweeps.get("agents", [])
                                                if int(a) != base_agents[sc.name]]
        agents_list = list(dict.fromkeys(agents_list))
        for agents in agents_list:
            sets = tuple(settings) if agents == base_agents[sc.name] else (base_topo,)
            for seed in seeds:
                plan.tasks.append(SimTask(tid, sc, agents, int(seed), sets, motion, encounter, init))
                tid += 1
    return plan


def _params_dict(p: TopologyParams) -> dict:
    return {k: v for k, v in dataclasses.asdict(p).items()}


def run_task(task: SimTask) -> dict:
    """Simulate once, estimate every setting at the end of every phase.

    Each record is judged against the explored-region truth of its window
    (``correct``; :mod:`swarm_topo_ros.sim.explored`) and also carries the
    whole arena's truth (``truth``, ``correct_vs_whole_arena``) and the
    estimate's ``verdict``, ``confidence`` and ``reasons``.

    The estimate of a phase uses ``t_end = phase.t_end`` and the window
    clipped to the phase start: ``window_start = max(phase.t_start, t_end -
    window)``; window None means the whole phase.  The estimate seed is the
    simulation seed.

    Returns:
        ``{"task_id", "label", "simulate_s", "host", "pid", "records"}`` where
        each record is a JSON-native dict of one estimate.
    """
    from swarm_topo_ros.sim.explored import arena_unambiguous, explored_truth
    from swarm_topo_ros.sim.run import simulate
    from swarm_topo_ros.topology.agent_groups import run_labels
    from swarm_topo_ros.topology.pipeline import estimate

    sc = task.scenario
    arena = sc.arena()
    truth = sc.truth()
    unambiguous = arena_unambiguous(arena)
    init = task.init if sc.init_mode is None else dataclasses.replace(task.init, mode=sc.init_mode)
    every = defaults.EXPLORED.sample_period
    tic = time.perf_counter()
    if sc.switching:
        sim = simulate(arena, task.agents, sc.duration, None, phases=sc.phases, seed=task.seed,
                       params=task.motion, encounter=task.encounter, init=init, record_every=every)
    else:
        sim = simulate(arena, task.agents, sc.duration, sc.phases[0].motion, seed=task.seed,
                       params=task.motion, encounter=task.encounter, init=init, record_every=every)
    sim_s = time.perf_counter() - tic
    events = sim.events
    records = []
    for params in task.settings:
        for k, phase in enumerate(sc.phases):
            span = phase.t_end - phase.t_start
            eff = span if params.window is None else min(float(params.window), span)
            tic = time.perf_counter()
            # as the base station: the run's agent groups up to the window's end
            est = estimate(events, dataclasses.replace(params, window=eff), t_end=phase.t_end, seed=task.seed,
                           t_min=phase.t_start, motion=phase.motion, agent_labels=run_labels(events, phase.t_end))
            est_s = time.perf_counter() - tic
            betti = [int(b) for b in est.betti]
            explored = explored_truth(arena, sim.times, sim.frames, phase.motion, est.window)
            paper = list(sc.paper_betti[k]) if sc.paper_betti is not None else None
            records.append({
                "scenario": sc.name,
                "phase": None if sc.single_phase else phase.name,
                "phase_index": k,
                "motion": phase.motion,
                "t_start": phase.t_start,
                "t_end": phase.t_end,
                "arena": sc.arena_source,
                "duration": sc.duration,
                "agents": task.agents,
                "seed": task.seed,
                "task_id": task.task_id,
                "parameters": _params_dict(params),
                "window_used": [float(est.window[0]), float(est.window[1])],
                "betti": betti,
                "truth": list(truth[k]),
                "explored_truth": list(explored.betti),
                "explored_b1_range": list(explored.b1_range),
                "unambiguous": unambiguous,
                "explored_fraction": explored.explored_fraction,
                "correct": explored.matches(betti),
                "correct_vs_whole_arena": betti == list(truth[k]),
                "verdict": est.verdict,
                "confidence": float(est.confidence),
                "reasons": list(est.reasons),
                "paper_betti": paper,
                "correct_vs_paper": None if paper is None else betti == paper,
                "n_events_total": len(events),
                "n_events_window": int(est.n_events_window),
                "n_events_used": int(est.n_events_used),
                "n_landmarks_used": int(est.n_landmarks),
                "timings": {"simulate_s": sim_s, "estimate_s": est_s,
                            **{f"{s}_s": float(v) for s, v in est.timings.items()}},
            })
    return {"task_id": task.task_id, "label": task.label, "simulate_s": sim_s, "host": socket.gethostname(),
            "pid": os.getpid(), "records": records}
