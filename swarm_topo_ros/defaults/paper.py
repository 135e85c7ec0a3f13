"""The numbers of the seed paper: Table I motion model, tau_exit, encounters, the start, Table II and cases 1-4.

Where the paper gives no number (zone width, encounter threshold, time step), the value chosen here says so.
Units: mm, s, mm/s.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

#: Natural-motion mean time before leaving the wall (paper Sec. V), s.
TAU_EXIT_NM = 7.69
#: tau_exit of pure wall following (never leave the wall), s.
TAU_EXIT_WF = math.inf
#: tau_exit of pure random walk (leave the wall at once), s.
TAU_EXIT_RW = 0.0

#: Motion-model names and their tau_exit, s.
MOTION_TAU_EXIT: dict[str, float] = {
    "NM": TAU_EXIT_NM,
    "WF": TAU_EXIT_WF,
    "RW": TAU_EXIT_RW,
}


@dataclass(frozen=True)
class ZoneParams:
    """One row of the paper's Table I (one zone of the motion model)."""

    speed: float  # mean speed, mm/s
    tau_stop: float  # mean time of motion before a stop, s
    p_short: float  # probability that a stop is short
    tau_short: float  # mean duration of a short stop, s
    tau_long: float  # mean duration of a long stop, s


@dataclass(frozen=True)
class MotionParams:
    """The cockroach finite state machine (paper Sec. III, Table I)."""

    #: Central zone C: diffusive random walk (Table I row C).
    central: ZoneParams = ZoneParams(speed=15.0, tau_stop=20.0, p_short=0.93, tau_short=0.5, tau_long=20.0)
    #: Peripheral zone P: wall following (Table I row P).
    peripheral: ZoneParams = ZoneParams(speed=10.0, tau_stop=20.0, p_short=0.93, tau_short=0.5, tau_long=20.0)
    #: Mean straight-segment length of the random walk l*, mm (Table I).
    segment_length: float = 30.0
    #: Mean time on the wall before leaving, s (7.69 = natural motion).
    tau_exit: float = TAU_EXIT_NM
    #: Width of the peripheral zone r_p, mm (not in the paper: about two
    #: body lengths of Blattella germanica, ~12 mm long).
    r_p: float = 20.0
    #: Distance of the wall-following track from the wall, mm.  Agents walk
    #: along the boundary of the arena shrunk by this much; a random walker
    #: that reaches that track is caught by the wall.  Must be < r_p.
    wall_offset: float = 10.0
    #: Body width of an agent, mm: passages narrower than this are refused.
    body_width: float = 8.0
    #: Spread of individual speeds: each agent walks at the zone's mean speed
    #: (Table I gives means) times its own factor ~ N(1, speed_spread),
    #: clipped to [0.5, 1.5].  Without it, wall followers going opposite
    #: ways round a ring at one speed meet only at two fixed points forever.
    speed_spread: float = 0.2
    #: Integration time step, s (1.5 mm of random walk per step at the mean speed).
    dt: float = 0.1


@dataclass(frozen=True)
class EncounterParams:
    """When two agents count as meeting (paper Sec. IV.B)."""

    #: Encounter threshold T_e, mm: a pair closer than this is in contact.
    threshold: float = 25.0
    #: Re-arm time, s: a pair that was in contact records a new event only
    #: after it has been out of contact for at least this long.  A pair in
    #: continuous contact is one event (at its onset), whatever this value.
    rearm: float = 0.0


@dataclass(frozen=True)
class InitParams:
    """Initial placement of the swarm (paper Sec. V: 'in close proximity')."""

    #: 'cluster' (all agents in a disc around ``start``) or 'uniform'.
    mode: str = "cluster"
    #: Radius of the starting cluster, mm.
    cluster_radius: float = 80.0


@dataclass(frozen=True)
class Phase:
    """One phase of a switching schedule: a motion model on [t_start, t_end], s."""

    name: str
    motion: str
    t_start: float
    t_end: float

    @property
    def tau_exit(self) -> float:
        return MOTION_TAU_EXIT[self.motion]


#: The switching experiment of the paper's Table II (on arena D3).
TABLE_II_PHASES: tuple[Phase, ...] = (
    Phase("I", "NM", 0.0, 40.0),
    Phase("II", "WF", 40.0, 150.0),
    Phase("III", "RW", 150.0, 300.0),
    Phase("IV", "WF", 300.0, 400.0),
)
#: What the paper found in each phase of Table II, (beta_0, beta_1).
TABLE_II_PAPER_BETTI: tuple[tuple[int, int], ...] = ((1, 0), (1, 1), (1, 1), (2, 2))
#: Agents of the switching experiment (paper Sec. V.B).
TABLE_II_AGENTS: int = 250


@dataclass(frozen=True)
class Case:
    """One of the paper's cases 1-4 (Sec. V.A)."""

    number: int
    arena: str
    motion: str
    agents: int
    duration: float  # s
    paper_betti: tuple[int, int]


#: Cases 1-4 of Sec. V.A: 150 agents, NM or WF, on D1 (no hole) or D2 (hole).
PAPER_CASES: dict[int, Case] = {
    # 300 s: from the clustered start the swarm diffuses slowly (D = v l*/2 = 225 mm^2/s); WF agents need
    # ~100 s to reach the wall and spread along it, NM agents to fill the corridor round the hole (the
    # paper's figures stop at 80 s but give no arena size; docs/defaults_history.md).
    1: Case(1, "d1", "NM", 150, 300.0, (1, 0)),
    2: Case(2, "d2", "NM", 150, 300.0, (1, 1)),
    3: Case(3, "d1", "WF", 150, 300.0, (1, 1)),
    4: Case(4, "d2", "WF", 150, 300.0, (2, 2)),
}


MOTION = MotionParams()
ENCOUNTER = EncounterParams()
INIT = InitParams()
