"""The cockroach motion model of the paper (Sec. III, Fig. 2, Table I), over arrays of agents (the loops of a step compiled: :mod:`.motion_kernels`).

Each agent is in one of two zones:

- central zone C: a diffusive random walk of straight segments whose lengths
  are exponential with mean l* (``segment_length``), at the C speed, with a
  uniform new heading U(0, 2 pi) after each segment;
- peripheral zone P: wall following at the P speed along the track
  ``wall_offset`` mm from the wall (the boundary the agent is on: outer wall
  or a hole's wall), in the direction it arrived in.  After an exponential
  time with mean ``tau_exit`` on the wall the agent leaves it at an angle
  U(0, pi) from the wall tangent, into the arena, and walks randomly again.
  ``tau_exit = inf`` never leaves (pure WF); ``0`` leaves at once (pure RW).

Each agent has its own speed factor (mean 1, spread ``speed_spread``), so
its speeds are the zone means of Table I times that factor.

In either zone an agent stops after an exponential time of motion with mean
``tau_stop``; a stop is short (probability ``p_short``, mean ``tau_short``)
or long (mean ``tau_long``).  A stopped agent keeps its zone and heading.

Every duration and length is consumed exactly within a step (a segment, a
stop or a wall phase ending mid-step ends there), so the sampled
distributions are exactly the model's, not rounded to the time step.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from swarm_topo_ros.defaults import INIT, MOTION, InitParams, MotionParams
from swarm_topo_ros.sim import motion_kernels as K
from swarm_topo_ros.sim.arena import Arena
from swarm_topo_ros.sim.track import EPS_U, Track

ZONE_C = 0
ZONE_P = 1


def validate_tau_exit(value) -> float:
    """``value`` as a float tau_exit in s, or ``ValueError`` with the reason."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"tau_exit must be a number of seconds, got {type(value).__name__} {value!r}")
    v = float(value)
    if math.isnan(v):
        raise ValueError("tau_exit must not be NaN (use inf for pure wall following)")
    if v < 0.0:
        raise ValueError(f"tau_exit must be >= 0 s (0 = pure random walk), got {v}")
    return v


@dataclass
class StepLog:
    """What happened in the last step, for tests and statistics (all (N,) arrays)."""

    captured: np.ndarray  # bool: reached the wall this step
    exited: np.ndarray  # bool: left the wall this step
    exit_angle: np.ndarray  # rad in (0, pi) from the wall tangent, NaN where not exited
    turned: np.ndarray  # bool: started a new random-walk segment this step
    stop_drawn: np.ndarray  # duration of a stop that started this step, s (NaN where none)


class Swarm:
    """N cockroach-like agents in an arena.

    Attributes:
        t: simulated time, s.
        pos: (N, 2) positions, mm.
        zone: (N,) ``ZONE_C`` or ``ZONE_P``.
        heading: (N,) heading of random walkers, rad.
        tau_exit: (N,) mean time on the wall before leaving, s (settable per agent).
        ring, s, wdir: (N,) wall-following ring, arclength on it (mm), direction (+1/-1).
    """

    def __init__(self, arena: Arena, n_agents: int, params: MotionParams = MOTION,
                 init: InitParams = INIT, seed: int = 0, start: tuple[float, float] | None = None):
        if n_agents < 1:
            raise ValueError(f"need at least one agent, got {n_agents}")
        if not 0.0 < params.wall_offset < params.r_p:
            raise ValueError(f"wall_offset ({params.wall_offset} mm) must lie in (0, r_p = {params.r_p} mm)")
        self.arena = arena
        self.params = params
        self.n = int(n_agents)
        self.rng = np.random.default_rng(seed)
        self.track = Track.from_arena(arena, params.wall_offset)
        self.t = 0.0
        n = self.n
        self.pos = self._initial_positions(init, start)
        self.zone = np.full(n, ZONE_C, dtype=np.int8)
        self.heading = self.rng.uniform(0.0, 2 * np.pi, n)
        self.seg_left = self.rng.exponential(params.segment_length, n)
        self.ring = np.zeros(n, dtype=np.int64)
        self.s = np.zeros(n)
        self.wdir = np.ones(n)
        self.tau_exit = np.full(n, validate_tau_exit(params.tau_exit))
        self.exit_left = np.full(n, np.inf)
        self.stop_left = np.zeros(n)
        self.until_stop = self.rng.exponential(params.central.tau_stop, n)
        #: (N,) individual speed factors (mean 1): speeds are zone mean x factor.
        self.speed_factor = np.clip(self.rng.normal(1.0, params.speed_spread, n), 0.5, 1.5) \
            if params.speed_spread > 0 else np.ones(n)
        self.last = StepLog(np.zeros(n, bool), np.zeros(n, bool), np.full(n, np.nan), np.zeros(n, bool), np.full(n, np.nan))

    # ------------------------------------------------------------------ setup
    def _initial_positions(self, init: InitParams, start) -> np.ndarray:
        if init.mode == "cluster":
            cx, cy = start if start is not None else self.arena.default_start()
            radius = init.cluster_radius
        elif init.mode == "uniform":
            x0, y0, x1, y1 = self.track.region.bounds
            cx, cy, radius = (x0 + x1) / 2, (y0 + y1) / 2, math.hypot(x1 - x0, y1 - y0) / 2
        else:
            raise ValueError(f"unknown initial placement {init.mode!r} (cluster or uniform)")
        out = np.empty((0, 2))
        for _ in range(200):  # rejection sampling in a disc, clipped to the walkable region
            m = 4 * (self.n - len(out)) + 16
            r = radius * np.sqrt(self.rng.uniform(0, 1, m))
            a = self.rng.uniform(0, 2 * np.pi, m)
            cand = np.column_stack([cx + r * np.cos(a), cy + r * np.sin(a)])
            out = np.vstack([out, cand[self.track.inside(cand)]])
            if len(out) >= self.n:
                return out[: self.n].copy()
        raise ValueError(f"cannot place {self.n} agents within {radius:g} mm of ({cx:g}, {cy:g}) inside the arena")

    # -------------------------------------------------------------- control
    def set_tau_exit(self, agents, value) -> None:
        """Set tau_exit (s) of ``agents`` (an index, index array, mask or ``slice(None)``).

        Raises ``ValueError`` for NaN, negative or non-numeric values and
        changes nothing then.  Agents on the wall draw a new exit time from
        the new mean (the exit process is memoryless, so this is exact).
        """
        v = validate_tau_exit(value)
        idx = np.arange(self.n)[agents]
        self.tau_exit[idx] = v
        on_wall = idx[self.zone[idx] == ZONE_P]
        self.exit_left[on_wall] = self._draw_exit(on_wall)

    def _draw_exit(self, idx: np.ndarray) -> np.ndarray:
        tau = self.tau_exit[idx]
        draws = self.rng.exponential(1.0, idx.size)
        with np.errstate(invalid="ignore"):
            out = draws * tau
        return np.where(np.isinf(tau), np.inf, out)

    def _start_stops(self, idx: np.ndarray) -> None:
        """Start a stop for agents ``idx`` and draw their next time to stop."""
        zp = [self.params.central, self.params.peripheral]
        z = self.zone[idx]
        p_short = np.where(z == ZONE_P, zp[1].p_short, zp[0].p_short)
        t_short = np.where(z == ZONE_P, zp[1].tau_short, zp[0].tau_short)
        t_long = np.where(z == ZONE_P, zp[1].tau_long, zp[0].tau_long)
        t_stop = np.where(z == ZONE_P, zp[1].tau_stop, zp[0].tau_stop)
        short = self.rng.uniform(0, 1, idx.size) < p_short
        self.stop_left[idx] = self.rng.exponential(1.0, idx.size) * np.where(short, t_short, t_long)
        self.until_stop[idx] = self.rng.exponential(1.0, idx.size) * t_stop

    # ----------------------------------------------------------------- step
    def step(self) -> None:
        """Advance every agent by ``params.dt`` seconds."""
        p = self.params
        n = self.n
        log = StepLog(np.zeros(n, bool), np.zeros(n, bool), np.full(n, np.nan), np.zeros(n, bool), np.full(n, np.nan))

        # time budget of this step: first finish stops, then move, then maybe stop again
        budget, move_time, stop_idx, wall, walk = K.plan_step(self.stop_left, self.until_stop, self.zone, p.dt,
                                                              ZONE_P)
        if wall.size:
            self._step_wall(wall, move_time[wall], log)
        if walk.size:
            self._step_walk(walk, move_time[walk], log)
        if stop_idx.size:
            rest = budget[stop_idx] - move_time[stop_idx]
            self._start_stops(stop_idx)
            log.stop_drawn[stop_idx] = self.stop_left[stop_idx]
            self.stop_left[stop_idx] = np.maximum(self.stop_left[stop_idx] - rest, 0.0)
        self._refresh_wall_positions()
        self.t = round(self.t + p.dt, 9)
        self.last = log

    def _step_wall(self, idx: np.ndarray, tmove: np.ndarray, log: StepLog) -> None:
        leave = K.wall_move(idx, tmove, self.params.peripheral.speed, self.speed_factor, self.exit_left, self.s,
                            self.wdir)
        if leave.size == 0:
            return
        theta = self.rng.uniform(0.0, np.pi, leave.size)
        K.wall_exit(leave, theta, self.track.arrays, self.ring, self.s, self.pos, self.heading, self.zone,
                    self.exit_left, log.exited, log.exit_angle, ZONE_C)
        self.seg_left[leave] = self.rng.exponential(self.params.segment_length, leave.size)

    def _step_walk(self, idx: np.ndarray, tmove: np.ndarray, log: StepLog) -> None:
        # leg 1: to the end of the current segment or of the step
        dist, leg1 = K.walk_legs(idx, tmove, self.params.central.speed, self.speed_factor, self.seg_left)
        done = self._advance(idx, leg1)
        # agents whose segment ended (and were not caught by the wall) turn and walk on
        turn = K.after_leg(idx, leg1, done, self.seg_left)
        t_idx = idx[turn]
        if t_idx.size:
            log.turned[t_idx] = True
            self.heading[t_idx] = self.rng.uniform(0.0, 2 * np.pi, t_idx.size)
            self.seg_left[t_idx] = self.rng.exponential(self.params.segment_length, t_idx.size)
            leg2 = np.minimum(dist[turn] - leg1[turn], self.seg_left[t_idx])
            self._advance(t_idx, leg2)
            self.seg_left[t_idx] -= leg2
        caught = idx[self.zone[idx] == ZONE_P]
        log.captured[caught] = True

    def _advance(self, idx: np.ndarray, length: np.ndarray) -> np.ndarray:
        """Walk agents ``idx`` straight by ``length`` mm; the wall catches those that reach it.

        Returns (len(idx),) bool: caught by the wall.
        """
        p0, p1 = K.leg_ends(self.pos, self.heading, idx, length)
        # only a leg that ends outside the walkable region can have reached the
        # track (a leg is <= 1.5 x speed x dt = 2.25 mm; at a reflex corner of the track a
        # leg may cut across the track's corner by less than that, still
        # wall_offset mm away from the wall itself)
        out = ~self.track.inside(p1)
        if not out.any():
            self.pos[idx] = p1
            return out
        caught, sign = K.land(idx, p0, p1, out, self.track.arrays, EPS_U, self.pos, self.heading, self.zone,
                              self.ring, self.s, ZONE_P)
        flat = sign == 0
        if flat.any():  # a heading perpendicular to the wall: either way along it
            sign[flat] = self.rng.choice([-1.0, 1.0], int(flat.sum()))
        self.wdir[caught] = sign
        self.exit_left[caught] = self._draw_exit(caught)
        return out

    def _refresh_wall_positions(self) -> None:
        K.refresh(self.zone, ZONE_P, self.ring, self.s, self.pos, self.track.arrays)

    @property
    def on_wall(self) -> np.ndarray:
        """(N,) bool: agents in the peripheral zone (wall following)."""
        return self.zone == ZONE_P

    @property
    def stopped(self) -> np.ndarray:
        """(N,) bool: agents currently in a stop."""
        return self.stop_left > 0
