"""One phase of a switching run as it ran: the record both controllers and the closed loop keep (pure)."""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from swarm_topo_ros.topology.significance import CONFIDENT

__all__ = ["PhaseRecord"]


@dataclass
class PhaseRecord:
    """One phase as it ran: name, motion, [t_start, t_end] s, final Betti numbers, events in its last
    window, and that barcode's verdict."""

    name: str
    motion: str
    t_start: float
    t_end: float
    betti: tuple[int, int]
    n_events: int
    verdict: str = CONFIDENT

    def to_dict(self) -> dict:
        return dataclasses.asdict(self) | {"betti": list(self.betti)}
