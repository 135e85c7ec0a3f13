"""The adaptive controller's protocol: one decision per periodic barcode of the current phase (pure).

The hold/extend protocol (``nodes/adaptive_controller.py``, ``docs/ros_graph.md``):
phase 0 (name ``"1"``) starts at t = 0 with a *provisional* end at the next
decision time ``T = period``; the emulator holds there.  At each decision time
the periodic barcode for ``T`` is observed by the
:class:`~swarm_topo_ros.control.adaptive.AdaptivePolicy` and the phase is

- **extended**: the same phase with ``t_end = T + period``;
- **switched**: it ends at ``T``; phase ``k + 1`` (name ``str(k + 2)``, the
  policy's next motion) starts at ``T`` with ``t_end = T + period``;
- **finished**: it ends at ``T`` and the run is over.

:class:`AdaptiveLoop` holds that rule; the adaptive controller node and the
closed loop (``protocol/closed_loop.py``) both drive it.  Times are sim time, s.
"""
from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass

from swarm_topo_ros.control.adaptive import AdaptiveParams, AdaptivePolicy, Observation
from swarm_topo_ros.control.phase_record import PhaseRecord, betti_pair, splits_free_space
from swarm_topo_ros.defaults import MOTION_TAU_EXIT, Phase
from swarm_topo_ros.topology.significance import CONFIDENT

__all__ = ["EXTEND", "FINISH", "SWITCH", "AdaptiveLoop", "Decision"]

EXTEND, SWITCH, FINISH = "extend", "switch", "finish"


@dataclass(frozen=True)
class Decision:
    """What to do at a decision time.

    Attributes:
        kind: ``EXTEND``, ``SWITCH`` or ``FINISH``.
        phase: the phase to publish next: the extended one, the new one (switch: set every biobot to
            ``phase.tau_exit`` first), or the ended one with ``t_end = T`` (finish).
        index: the phase's index (0-based).
        ended: the phase that ended at ``T`` (None when extended).
    """

    kind: str
    phase: Phase
    index: int
    ended: PhaseRecord | None = None


class AdaptiveLoop:
    """Phases and decisions of an adaptive run.

    Args:
        params: the policy's parameters.
        period: the base station's barcode period, s (one decision per barcode).

    Attributes:
        policy: the :class:`AdaptivePolicy` (its ``history``: the ended phases' Betti numbers).
        phase: the current phase; index: its index.
        records: the ended phases, in order (each with its periodic barcodes counted: ``n_periodic``,
            ``n_split``).
        finished: True once the run is over.
    """

    def __init__(self, params: AdaptiveParams, period: float) -> None:
        if not period > 0:
            raise ValueError(f"barcode period must be > 0 s, got {period}")
        unknown = [m for m in params.sequence if m not in MOTION_TAU_EXIT]
        if not params.sequence or unknown:
            raise ValueError(f"adaptive sequence {list(params.sequence)}: must be non-empty motions of "
                             f"{', '.join(MOTION_TAU_EXIT)}")
        self.period = float(period)
        self.policy = AdaptivePolicy(params)
        self.index = 0
        self.phase = Phase("1", self.policy.motion(), 0.0, self.next_time(0.0))
        self.records: list[PhaseRecord] = []
        self.finished = False
        self._periodic = 0  # the current phase's barcodes so far
        self._split = 0  # of them, those that split the free space

    def next_time(self, t: float) -> float:
        """The decision time after ``t`` (s)."""
        return round(t + self.period, 9)

    @property
    def awaiting(self) -> float | None:
        """Sim time (s) of the next decision (the current phase's provisional end); None once finished."""
        return None if self.finished else self.phase.t_end

    def decide(self, t: float, betti: tuple[int, int], n_events: int, window: float, verdict: str,
               threshold: float | None = None, previous_betti: Sequence[int] | None = None,
               pieces: int = 1) -> Decision:
        """Take the periodic barcode at decision time ``t`` (s): its Betti numbers, the events in its
        window, the window's length (s), its verdict, its persistence threshold (s, None: not known), its
        confirming window's Betti numbers (None or empty: none, or not known) and the components of its
        landmark complex (:func:`~swarm_topo_ros.control.phase_record.complex_pieces`)."""
        if self.finished:
            raise RuntimeError(f"the adaptive run is over; no decision at t = {t:g} s")
        betti = (int(betti[0]), int(betti[1]))
        prev = betti_pair(previous_betti)
        confident = verdict == CONFIDENT
        self._periodic += 1
        self._split += splits_free_space(betti, pieces)
        if not self.policy.observe(Observation(t, betti, int(n_events), float(window), confident, prev)):
            self.phase = dataclasses.replace(self.phase, t_end=self.next_time(t))
            return Decision(EXTEND, self.phase, self.index)
        ended = dataclasses.replace(self.phase, t_end=t)
        record = PhaseRecord(name=ended.name, motion=ended.motion, t_start=ended.t_start, t_end=t, betti=betti,
                             n_events=int(n_events), verdict=verdict, threshold=threshold, previous_betti=prev,
                             n_periodic=self._periodic, n_split=self._split)
        self.records.append(record)
        self._periodic = self._split = 0
        if self.policy.end_phase(t, betti, confident, threshold, prev):
            self.finished = True
            self.phase = ended
            return Decision(FINISH, ended, self.index, record)
        self.index += 1
        self.phase = Phase(str(self.index + 1), self.policy.motion(), t, self.next_time(t))
        return Decision(SWITCH, self.phase, self.index, record)
