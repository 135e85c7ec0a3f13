"""Scenarios of the accuracy study: what is simulated and what the right answer is.

A :class:`StudyScenario` carries its arena as WKB (exact coordinates), so a worker
process or a remote Dask worker rebuilds the very same polygon without reading
any file.  Every number comes from :mod:`swarm_topo_ros.defaults`, read when a
scenario is built (not when this module is imported), so tuned defaults are
picked up.

Every scenario is a list of phases; an estimate is made at the end of each
phase with its window clipped to the phase start.  A case (or an arena run)
is one phase ``[0, duration]``; ``switching`` is the paper's Table II on d3;
:func:`generated_scenarios` gives one-phase runs on seeded random arenas.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import shapely

from swarm_topo_ros import defaults
from swarm_topo_ros.defaults import Phase
from swarm_topo_ros.sim.arena import Arena, builtin_arena, load_arena

#: Names accepted by :func:`named_scenario` (``all`` = every one of them).
SCENARIO_NAMES = ("case1", "case2", "case3", "case4", "switching")


@dataclass(frozen=True)
class StudyScenario:
    """One simulated experiment of the accuracy study (offline; what ``swarm-topo run`` launches is
    :class:`swarm_topo_ros.launch.scenario.RunScenario`).

    Attributes:
        name: ``case1`` .. ``case4``, ``switching`` or ``<arena>-<motion>``.
        arena_name, arena_source: as in :class:`~swarm_topo_ros.sim.arena.Arena`.
        arena_wkb: the validated, oriented arena geometry as WKB (mm).
        agents: default number of agents.
        duration: simulated time, s.
        phases: motion phases; the estimates are made at each phase's end.
        switching: True if the motion changes between phases (the run is
            simulated with ``phases=``), False for one motion throughout.
        paper_betti: what the paper reports, one (b0, b1) per phase (None if
            the paper has no such experiment).
        init_mode: initial placement override (``"cluster"`` or
            ``"uniform"``, as ``InitParams.mode``); None = the study's
            ``InitParams`` (defaults.INIT).  Generated arenas use ``"uniform"``.
    """

    name: str
    arena_name: str
    arena_source: str
    arena_wkb: bytes
    agents: int
    duration: float
    phases: tuple[Phase, ...]
    switching: bool = False
    paper_betti: tuple[tuple[int, int], ...] | None = None
    init_mode: str | None = None

    def arena(self) -> Arena:
        """The arena, rebuilt bit-for-bit from WKB."""
        return Arena(name=self.arena_name, geometry=shapely.from_wkb(self.arena_wkb), source=self.arena_source)

    def truth(self) -> tuple[tuple[int, int], ...]:
        """Ground truth per phase from the geometry: boundary for WF, region otherwise."""
        arena = self.arena()
        return tuple(arena.truth(p.motion) for p in self.phases)

    @property
    def single_phase(self) -> bool:
        return len(self.phases) == 1


def _from_arena(name: str, arena: Arena, agents: int, duration: float, phases, switching: bool,
                paper, init_mode: str | None = None) -> StudyScenario:
    return StudyScenario(name=name, arena_name=arena.name, arena_source=arena.source,
                    arena_wkb=shapely.to_wkb(arena.geometry), agents=int(agents), duration=float(duration),
                    phases=tuple(phases), switching=switching,
                    paper_betti=None if paper is None else tuple(tuple(b) for b in paper), init_mode=init_mode)


def named_scenario(name: str, duration: float | None = None) -> StudyScenario:
    """``case1`` .. ``case4`` (defaults.PAPER_CASES) or ``switching`` (Table II on d3).

    ``duration`` overrides a case's simulated time (s); the switching run's
    duration is fixed by its phases.
    """
    key = name.lower()
    if key.startswith("case") and key[4:].isdigit() and int(key[4:]) in defaults.PAPER_CASES:
        case = defaults.PAPER_CASES[int(key[4:])]
        dur = float(duration) if duration else float(case.duration)
        phase = Phase("-", case.motion, 0.0, dur)
        return _from_arena(key, builtin_arena(case.arena), case.agents, dur, [phase], False, [case.paper_betti])
    if key == "switching":
        if duration:
            raise ValueError("the switching scenario's duration is fixed by defaults.TABLE_II_PHASES")
        phases = sorted(defaults.TABLE_II_PHASES, key=lambda p: p.t_start)
        return _from_arena("switching", builtin_arena("d3"), defaults.TABLE_II_AGENTS, phases[-1].t_end,
                           phases, True, defaults.TABLE_II_PAPER_BETTI)
    raise ValueError(f"unknown scenario {name!r} (choose from {', '.join(SCENARIO_NAMES)}, all)")


def arena_scenario(spec: str, motion: str, duration: float, agents: int) -> StudyScenario:
    """Any arena (``d1|d2|d3|FILE``) under one motion model for ``duration`` s.

    Raises :class:`~swarm_topo_ros.sim.arena.ArenaError` on a bad arena.
    """
    if motion not in defaults.MOTION_TAU_EXIT:
        raise ValueError(f"unknown motion {motion!r} (choose from {', '.join(sorted(defaults.MOTION_TAU_EXIT))})")
    arena = load_arena(spec)
    return _from_arena(f"{arena.name}-{motion}", arena, agents, duration, [Phase("-", motion, 0.0, float(duration))],
                       False, None)


def generated_scenarios(first_arena: int, n_arenas: int, holes: list[int | None] | None, motion: str = "RW",
                        duration: float | None = None, density: float | None = None, regions: int | None = 1,
                        size: float | None = None, min_hole: float | None = None) -> list[StudyScenario]:
    """One scenario per generated arena, seeds ``first_arena .. first_arena + n_arenas - 1``.

    Args:
        first_arena, n_arenas: generator seeds (defaults.ARENA_GENERATOR.heldout_first_seed
            and up are held out for reporting; tune below it).
        holes: hole counts cycled over the seeds (seed k gets ``holes[k % len(holes)]``);
            None, or a None entry, = random (the generator's choice).
        motion: motion model of the single phase ``[0, duration]``.
        duration: simulated time, s (None: defaults.ARENA_GENERATOR.duration).
        density: agents per mm^2 (None: the paper's density,
            ``density_reference_agents`` on the built-in ``density_reference_arena``).
        regions, size: as in :func:`~swarm_topo_ros.sim.arena_generator.generate_arena` (mm).
        min_hole: the generator's smallest hole width, mm (None: its default).

    Every scenario is named ``gen<seed>-h<holes>``, has ``round(density x area)``
    agents (at least 2) and starts uniformly spread (``init_mode="uniform"``).
    Raises :class:`~swarm_topo_ros.sim.arena.ArenaError` for impossible arena options.
    """
    from swarm_topo_ros.sim.arena_generator import generate_arena

    if motion not in defaults.MOTION_TAU_EXIT:
        raise ValueError(f"unknown motion {motion!r} (choose from {', '.join(sorted(defaults.MOTION_TAU_EXIT))})")
    gen = defaults.ARENA_GENERATOR
    params = gen if min_hole is None else dataclasses.replace(gen, hole_min_size=float(min_hole))
    if density is None:
        density = gen.density_reference_agents / builtin_arena(gen.density_reference_arena).geometry.area
    dur = float(gen.duration if duration is None else duration)
    cycle = list(holes) if holes else [None]
    out = []
    for seed in range(int(first_arena), int(first_arena) + int(n_arenas)):
        arena = generate_arena(seed, holes=cycle[seed % len(cycle)], regions=regions, size=size, params=params)
        h = arena.truth_interior()[1]
        agents = max(2, round(density * arena.geometry.area))
        out.append(_from_arena(f"gen{seed}-h{h}", arena, agents, dur, [Phase("-", motion, 0.0, dur)], False, None,
                               init_mode="uniform"))
    return out
