"""One phase as it ended: the one record the controllers, the closed loop, the map and the summary share (pure).

A :class:`PhaseRecord` is the estimate that ended a phase (its motion, Betti
numbers, verdict, end time) and, where known, the phase's name, start and the
events of that estimate's window.  The map (``control/map_description.py``)
reads motion, Betti numbers, end time and verdict; the adaptive loop, the
closed loop and the adaptive controller keep the whole record
(:meth:`PhaseRecord.to_dict` is what ``summary.json`` and the study records
hold).
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from swarm_topo_ros.topology.significance import CONFIDENT, UNDETERMINED, grown_trace

__all__ = ["PhaseRecord", "betti_pair", "complex_pieces", "splits_free_space", "verdict_of"]


def verdict_of(confident: bool | None) -> str | None:
    """The verdict string of a yes/no/unknown confidence: "confident", "undetermined" or None."""
    return None if confident is None else CONFIDENT if confident else UNDETERMINED


def splits_free_space(betti: Sequence[int], pieces: int = 1) -> bool:
    """Whether an estimate splits the free space into components: beta_0 > 1, or a landmark complex in more
    than one piece (``pieces``, :func:`complex_pieces`; with ``TopologyParams.join_met_pieces`` the pieces of
    agents that met count as one component).  Counted over a phase's periodic barcodes as evidence of a
    narrow passage (``PhaseRecord.n_split``, docs/mapping.md)."""
    return (len(betti) > 0 and int(betti[0]) > 1) or int(pieces) > 1


def complex_pieces(h0_deaths: Iterable[float]) -> int:
    """Components of a landmark complex: its H0 bars that never die (deaths, s; a message's dimension-0
    ``intervals``' ``death``, a barcode's ``h0[:, 1]``)."""
    return sum(1 for d in h0_deaths if math.isinf(float(d)))


def betti_pair(b: Sequence[int] | None) -> tuple[int, int] | None:
    """(beta_0, beta_1) of a sequence (a message's ``uint32[]``, a JSON list); None for None or an empty one,
    beta_1 = 0 when only beta_0 is given."""
    if b is None or len(b) == 0:
        return None
    return (int(b[0]), int(b[1]) if len(b) > 1 else 0)


@dataclass(frozen=True, kw_only=True)
class PhaseRecord:
    """One phase as it ended.

    Attributes:
        motion: NM, WF or RW.
        betti: (beta_0, beta_1) of the estimate that ended it.
        t_end: sim time the phase ended, s.
        verdict: that estimate's verdict ("confident" / "undetermined"); None: not known, weighed as
            confident.
        name, t_start (s), n_events: the phase's name, start, and the events in that estimate's window
            ("", 0.0, 0 where not known).
        threshold: that estimate's persistence threshold, s (None: not known); an interior estimate's
            resolution in mm follows from it (topology/hole_resolution.py).
        previous_betti: its confirming window's Betti numbers (None: none, or not known).
        n_periodic, n_split: the phase's periodic barcodes (the one that ended it included) and how many
            of them split the free space (:func:`splits_free_space`); 0, 0 where none were computed (the
            schedule controller's closed loop computes phase ends only).
    """

    motion: str
    betti: tuple[int, int]
    t_end: float = 0.0
    verdict: str | None = None
    name: str = ""
    t_start: float = 0.0
    n_events: int = 0
    threshold: float | None = None
    previous_betti: tuple[int, int] | None = None
    n_periodic: int = 0
    n_split: int = 0

    @property
    def grown(self) -> bool:
        """Whether the estimate is confident only as a growing wall trace (at least these circles:
        :func:`~swarm_topo_ros.topology.significance.grown_trace`)."""
        return grown_trace(self.betti, self.previous_betti, self.verdict)

    @property
    def trusted(self) -> bool:
        """Whether the verdict does not say undetermined."""
        return self.verdict != UNDETERMINED

    @property
    def confident(self) -> bool | None:
        """True: confident, False: undetermined, None: not known."""
        return None if self.verdict is None else self.verdict == CONFIDENT

    def to_dict(self) -> dict:
        """JSON-native: name, motion, t_start, t_end, betti (a list), n_events, verdict, threshold,
        previous_betti (a list or None), n_periodic, n_split."""
        d = dataclasses.asdict(self)
        return {k: d[k] for k in ("name", "motion", "t_start", "t_end")} | {
            "betti": list(self.betti), "n_events": self.n_events, "verdict": self.verdict,
            "threshold": self.threshold,
            "previous_betti": None if self.previous_betti is None else list(self.previous_betti),
            "n_periodic": self.n_periodic, "n_split": self.n_split}
