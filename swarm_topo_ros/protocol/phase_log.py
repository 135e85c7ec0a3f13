"""Controller phase messages -> the phases of a run and the sim time each one ends (pure).

The controller publishes ``/controller/phase`` (``ControllerPhase``:
index, name, motion, t_start, t_end, finished, header stamp) at every phase
start, again when it moves a provisional end (the adaptive controller), and a
last ``finished`` message.  The rule, used by the base station, by
``swarm-topo analyze`` on a bag, and by the closed loop:

- a message with another index, or ``finished``, *closes* the current phase;
  it ends at its ``t_end`` if finite, else at the new phase's ``t_start``,
  else (finished) at the finished message's stamp;
- a message with a new index (not finished) opens a phase; one with the
  current index updates it (e.g. a new provisional ``t_end``).

Messages are taken in the order they arrived; times are sim time, s.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

from swarm_topo_ros.timebase import TIME_TOL

__all__ = ["LoggedPhase", "PhaseLog"]


@dataclass(frozen=True)
class LoggedPhase:
    """One controller phase as known so far.

    Attributes:
        index, name, motion: as in the messages.
        t_start, t_end: s; ``t_end`` may be provisional or inf while the phase runs.
        end: s, the sim time the phase ended (None while it is open).
    """

    index: int
    name: str
    motion: str
    t_start: float
    t_end: float
    end: float | None = None

    @property
    def closed(self) -> bool:
        """True once a later message ended the phase."""
        return self.end is not None


class PhaseLog:
    """The phases of a run, from its phase messages in arrival order.

    Attributes:
        phases: every phase seen, oldest first (the last one may be open).
    """

    def __init__(self) -> None:
        self.phases: list[LoggedPhase] = []

    @property
    def current(self) -> LoggedPhase | None:
        """The newest phase (open or closed), None before any message."""
        return self.phases[-1] if self.phases else None

    @property
    def starts(self) -> list[float]:
        """Start times (s) of the phases seen, in order."""
        return [ph.t_start for ph in self.phases]

    def update(self, index: int, name: str, motion: str, t_start: float, t_end: float, finished: bool,
               stamp: float) -> LoggedPhase | None:
        """Take one phase message (``stamp``: its header stamp, s); returns the phase it closed, if any."""
        cur = self.current
        closed = None
        if cur is not None and not cur.closed and (index != cur.index or finished):
            if math.isfinite(cur.t_end):
                end = cur.t_end
            elif not finished:
                end = float(t_start)
            else:
                end = round(float(stamp), 9)
            closed = self.phases[-1] = replace(cur, end=end)
        if finished:
            return closed
        new = LoggedPhase(int(index), str(name), str(motion), float(t_start), float(t_end))
        if cur is None or index != cur.index:
            self.phases.append(new)
        else:  # an update of the current phase (e.g. a new provisional t_end)
            self.phases[-1] = replace(new, end=self.phases[-1].end)
        return closed

    def phase_at(self, t: float) -> LoggedPhase | None:
        """The phase a window ending at sim time ``t`` (s) belongs to: the last one started before ``t``
        (a boundary instant belongs to the phase that ends there; the first phase also holds at its start)."""
        for k in range(len(self.phases) - 1, -1, -1):
            ph = self.phases[k]
            if ph.t_start < t - TIME_TOL or (k == 0 and ph.t_start <= t + TIME_TOL):
                return ph
        return None

    def waiting_for_phase(self, t: float) -> bool:
        """True if sim time ``t`` (s) lies past the open current phase's end: the phase ``t`` belongs to
        is not known until the next phase message comes."""
        cur = self.current
        return cur is not None and not cur.closed and cur.t_end < t - TIME_TOL
