"""Which sim times a node believes: the emulator's clock never goes back and, under its hold, never passes a phase end (pure).

rclpy 7.1 (Jazzy) hands a subscription callback no publisher identity (its
message info has stamps and sequence numbers only), so without DDS Security a
message cannot be tied to the emulator.  What the emulator's clock can and
cannot do can: its sim time is monotone, and with ``controller_hold`` (as the
launcher runs it) it waits at the current controller phase's ``t_end`` until
the controller publishes the next phase, so a ``/clock`` or ``/swarm/status``
stamp beyond that ``t_end``, or before the newest accepted one, is not the
emulator's.  Such a stamp is dropped and counted (:attr:`ClockGuard.dropped`);
the node warns.  A forger who publishes stamps inside the band the emulator
could have reached is not caught here (docs/ros_graph.md "Trusted inputs").
Times are sim time, s.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from swarm_topo_ros.timebase import TIME_TOL

__all__ = ["ClockGuard", "BACKWARDS", "BEYOND_HOLD"]

BACKWARDS = "backwards"
BEYOND_HOLD = "beyond the phase end"


@dataclass
class ClockGuard:
    """Admits sim-time stamps that the emulator could have published.

    Attributes:
        hold: True when the emulator holds at each phase's ``t_end`` (then :meth:`admit` refuses a stamp
            past the ``limit`` it is given).
        t: the newest admitted stamp, s (None before any).
        dropped: per reason (``BACKWARDS``, ``BEYOND_HOLD``), the stamps refused.
        last_drop: the latest refused stamp and its reason (for the warning), or None.
    """

    hold: bool = False
    tol: float = TIME_TOL
    t: float | None = None
    dropped: dict[str, int] = field(default_factory=lambda: {BACKWARDS: 0, BEYOND_HOLD: 0})
    last_drop: tuple[float, str] | None = None

    def check(self, t: float, limit: float | None = None) -> str | None:
        """Why stamp ``t`` (s) is refused, or None if it is admissible; ``limit``: the current phase's
        ``t_end`` (s; None or inf: no phase bounds the clock yet)."""
        if not math.isfinite(t):
            return BEYOND_HOLD
        if self.t is not None and t < self.t - self.tol:
            return BACKWARDS
        if self.hold and limit is not None and math.isfinite(limit) and t > limit + self.tol:
            return BEYOND_HOLD
        return None

    def admit(self, t: float, limit: float | None = None) -> bool:
        """Admit stamp ``t`` (s): True and remembered if :meth:`check` finds nothing, else counted."""
        why = self.check(t, limit)
        if why is None:
            self.t = t if self.t is None else max(self.t, t)
            return True
        self.dropped[why] += 1
        self.last_drop = (t, why)
        return False

    @property
    def n_dropped(self) -> int:
        """Stamps refused, all reasons."""
        return sum(self.dropped.values())
