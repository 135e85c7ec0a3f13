"""The emulator's world: the swarm, its contact detector and the tau_exit switches due between steps (pure).

:class:`EmulatedWorld` is what the emulator node steps between ROS callbacks.
A new ``tau_exit`` of a biobot is visible at once, and its exit-time draw is
taken before the next step, in agent order
(:class:`~swarm_topo_ros.protocol.tau_queue.TauExitQueue`: a seed gives the
same run whatever order DDS delivered the requests in).  Contacts present at
the start are not onsets.  Times in s, positions in mm.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from swarm_topo_ros.defaults import ENCOUNTER, INIT, MOTION
from swarm_topo_ros.protocol.tau_queue import TauExitQueue
from swarm_topo_ros.sim.arena import Arena
from swarm_topo_ros.sim.encounters import EncounterDetector
from swarm_topo_ros.sim.motion import Swarm, validate_tau_exit

__all__ = ["EmulatedWorld"]


class EmulatedWorld:
    """The swarm and its detector (see the module docstring).

    Args:
        arena: the arena (mm).
        n: agents.
        tau_exit: every agent's first tau_exit, s (validated).
        dt: time step, s.
        init: initial placement ("cluster" or "uniform").
        seed: random seed of placement and motion.

    Attributes:
        swarm, detector: the world; steps: steps taken.
    """

    def __init__(self, arena: Arena, n: int, *, tau_exit: float, dt: float, init: str, seed: int) -> None:
        self.swarm = Swarm(arena, n, replace(MOTION, tau_exit=validate_tau_exit(tau_exit), dt=dt),
                           replace(INIT, mode=init), seed=seed)
        self.detector = EncounterDetector(n, ENCOUNTER)
        self.detector.update(self.swarm.t, self.swarm.pos)  # contacts at t0 are not onsets
        self.tau_queue = TauExitQueue()
        self.steps = 0

    @property
    def t(self) -> float:
        """Sim time, s."""
        return self.swarm.t

    def queue_tau_exit(self, index: int, value: float) -> None:
        """Agent ``index`` takes tau_exit ``value`` (s): visible at once, its exit-time draw before the next step."""
        if self.tau_queue.request(index, value, float(self.swarm.tau_exit[index])):
            self.swarm.tau_exit[index] = float(value)

    def step(self) -> np.ndarray:
        """Take the due tau_exit draws, advance one step; the contact onsets at the new :attr:`t`: (k, 2) int64
        pairs ``(i, j)``, ``i < j``, sorted."""
        for agents, value in self.tau_queue.drain():
            self.swarm.set_tau_exit(agents, value)
        self.swarm.step()
        self.steps += 1
        return self.detector.update(self.swarm.t, self.swarm.pos)
