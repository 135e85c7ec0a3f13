"""The largest values an option may take."""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class InputLimits:
    """The largest values an option may take (cli/validate.py, launch/scenario.py): beyond them a number
    cannot be meant, and the run would go on until killed (issue 22: ``--duration 1e12`` was accepted)."""

    #: Longest sim time of one run or simulation, s: one day, 216 x Table II's 400 s.
    max_sim_duration: float = 86_400.0
    #: Longest wall-clock timeout, s: one week (a day of sim time paced at a tenth of real time is ten days; a
    #: slower pace than that is not a run anyone waits for).
    max_wall_timeout: float = 7 * 86_400.0


LIMITS = InputLimits()
