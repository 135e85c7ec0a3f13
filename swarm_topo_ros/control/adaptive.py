"""Adaptive switching of tau_exit from what the base station publishes.

The paper picks its phase lengths by hand (Table II) and names better
control of the switching as future work.  This policy runs the same sequence
of motions, NM -> WF -> RW -> WF (-> RW -> WF ...), but ends each phase once
the phase has told what it can:

- its barcode is *stable*: the persistent Betti numbers of the last
  ``stable_updates`` barcodes of the phase agree;
- it is old enough: ``min_phase`` s, and for wall following
  ``min_phase_wf`` (walkers must reach the walls), for random walk
  ``min_phase_rw`` (walkers must get through narrow passages);
- a wall-following phase has *closed* its boundary (``closed_boundary``):
  every component has a loop, beta_1 >= beta_0, since the boundary of a
  bounded planar region is a union of closed curves;
- a wall-following phase after a random walk confirms the map of the
  interior phases (``wait_to_confirm``), unless ``max_phase`` is reached;
- its latest barcode is *confident* (``require_confident``: the estimate's
  own verdict, topology/significance.py), so the map is one it stands behind;
- optionally the swarm is *mixed*: the encounter rate (events per second,
  which falls as a crowded swarm spreads out) changed by less than
  ``rate_tolerance`` over those barcodes (1.0, the default, turns this off:
  measured, it kept the first phase at 80-100 s without a better map),

and never later than ``max_phase`` s (random walks: ``max_phase_rw``).  The run ends once a wall-following
phase that follows a random-walk phase confirms the map (its boundary count
agrees with the interior estimate: see :mod:`.map_description`), or at
``max_duration``.

It sees only barcodes (Betti numbers), event counts and time: never
positions or the arena's truth.  docs/adaptive.md has the measurements that
chose the defaults.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from swarm_topo_ros.control.map_description import describe_map
from swarm_topo_ros.control.phase_record import PhaseRecord, betti_pair, verdict_of
from swarm_topo_ros.defaults import MOTION_TAU_EXIT


@dataclass(frozen=True)
class AdaptiveParams:
    """Knobs of the adaptive policy (times in s)."""

    #: Motions in order; after the last, the policy repeats the last two.
    sequence: tuple[str, ...] = ("NM", "WF", "RW", "WF")
    #: Barcodes of a phase that must agree before it may end.
    stable_updates: int = 3
    #: Largest relative change of the encounter rate over those barcodes
    #: (1.0 = no rate test; 0.3 held the NM phase to 80 s and gave 7/10
    #: correct maps on D3 against 8/10 without: docs/adaptive.md).
    rate_tolerance: float = 1.0
    #: Shortest phase, s (a barcode needs events of the phase to stand on).
    min_phase: float = 30.0
    #: Shortest wall-following phase, s: after a switch to WF, the random
    #: walkers must first reach a wall and the window fill with wall-following
    #: events.  Measured on D3 (barcodes every 10 s of the Table II run, seeds
    #: 0-9): phase IV's (2, 2) first appears 70 s after the switch to WF in 6
    #: seeds, 90-100 s in 3, never in 1.
    min_phase_wf: float = 60.0
    #: Shortest random-walk phase, s: time for random walkers to get through
    #: narrow passages (they bounce at a passage's mouth, paper Sec. V.B).
    #: 60 s: on D3 the right octagon's hole shows 10-40 s (median 30 s) into
    #: Table II's RW phase; RW phases ended after 30-60 s without it in 6/10 seeds when
    #: only ``min_phase`` (30 s) applied (docs/adaptive.md).
    min_phase_rw: float = 60.0
    #: A wall-following phase may end (before ``max_phase``) only once every
    #: component of its estimate has a loop (beta_1 >= beta_0): the boundary
    #: of a bounded planar region is a union of closed curves, so a component
    #: without a loop is a wall the swarm has not yet traced round.
    closed_boundary: bool = True
    #: A wall-following phase after a random walk goes on (up to
    #: ``max_phase``) while its Betti numbers do not confirm the map of the
    #: interior phases, instead of ending on a stable but inconclusive barcode
    #: (D3, seeds 0-19: 17/20 correct maps, mean 443 s, against 16/20 and
    #: 520 s without: a WF phase that waits costs less than another RW/WF cycle).
    wait_to_confirm: bool = True
    #: A phase may end (before ``max_phase``) only on a barcode whose verdict
    #: is confident (topology/significance.py), so a run ends with a map it can
    #: stand behind: an undetermined estimate keeps the phase going.
    require_confident: bool = True
    #: The run ends (before ``max_duration``) only on a map that rests on
    #: confident phases alone (``TopologicalMap.confident``): a consistent map
    #: built on a phase that ended undetermined at ``max_phase`` explores on.
    require_confident_map: bool = True
    #: Longest natural-motion (NM) or wall-following phase, s (Table II's longest phase is 150 s).
    max_phase: float = 150.0
    #: Longest random-walk phase, s.  240 s (the first ~70 s of a D3 random walk cannot be confident)
    #: gave 5 more confident maps of 70 tuning runs and 1 more of 70 fresh held-out ones (28 -> 29/50
    #: generated, 15 -> 15/20 D3: docs/accuracy.md, "Session 14"), so it stays at max_phase's 150 s.
    max_phase_rw: float = 150.0
    #: Longest run, s.
    max_duration: float = 800.0


@dataclass
class Observation:
    """One barcode of the current phase: its time (s), Betti numbers, events in its window, verdict."""

    t: float
    betti: tuple[int, int]
    n_events: int
    window: float  # s, length of the window the barcode used
    confident: bool = True  # the barcode's verdict is "confident"
    previous_betti: tuple[int, int] | None = None  # its confirming window's Betti numbers (None: not known)


@dataclass
class AdaptivePolicy:
    """Decides, barcode by barcode, when to switch to the next motion."""

    params: AdaptiveParams = field(default_factory=AdaptiveParams)
    phase_index: int = 0
    phase_start: float = 0.0
    history: list[PhaseRecord] = field(default_factory=list)
    _obs: list[Observation] = field(default_factory=list)
    finished: bool = False

    def motion(self, index: int | None = None) -> str:
        """Motion of phase ``index`` (default: the current one): after the sequence its last two motions in
        turn (the last one again, for a sequence of one)."""
        i = self.phase_index if index is None else index
        seq = self.params.sequence
        if i < len(seq):
            return seq[i]
        tail = seq[-2:]
        return tail[(i - len(seq)) % len(tail)]

    @property
    def tau_exit(self) -> float:
        return MOTION_TAU_EXIT[self.motion()]

    def min_phase(self) -> float:
        """Shortest length of the current phase, s."""
        p = self.params
        extra = {"WF": p.min_phase_wf, "RW": p.min_phase_rw}.get(self.motion(), 0.0)
        return max(p.min_phase, extra)

    def max_phase(self) -> float:
        """Longest length of the current phase, s."""
        p = self.params
        return p.max_phase_rw if self.motion() == "RW" else p.max_phase

    def observe(self, obs: Observation) -> bool:
        """Take one barcode of the current phase; True if the phase should end now."""
        if self.finished:
            return False
        self._obs.append(obs)
        age = obs.t - self.phase_start
        if obs.t >= self.params.max_duration or age >= self.max_phase():
            return True
        if age < self.min_phase():
            return False
        k = self.params.stable_updates
        last = self._obs[-k:]
        if len(last) < k or len({o.betti for o in last}) != 1:
            return False
        if self.params.require_confident and not obs.confident:
            return False  # the estimate itself says it does not know yet
        if self.motion() == "WF":
            b0, b1 = obs.betti
            if self.params.closed_boundary and b1 < b0:
                return False  # a component of the boundary without a loop: not traced round yet
            if self.params.wait_to_confirm and self._contradicts_interior(obs):
                return False  # the walls do not (yet) show the boundaries the interior phases predict
        rates = [o.n_events / o.window for o in last if o.window > 0]
        if len(rates) < k or min(rates) <= 0:
            return False
        return (max(rates) - min(rates)) / max(rates) <= self.params.rate_tolerance

    def _contradicts_interior(self, obs: Observation) -> bool:
        """Whether ending this WF phase on ``obs`` would leave the map not corroborated (False before any RW);
        a growing trace never corroborates it (:mod:`.map_description`)."""
        if not any(p.motion == "RW" for p in self.history):
            return False
        end = PhaseRecord(motion="WF", betti=(int(obs.betti[0]), int(obs.betti[1])),
                          verdict=verdict_of(True) if obs.confident else None, previous_betti=obs.previous_betti)
        return not describe_map(self.history + [end]).consistent

    def end_phase(self, t: float, betti: tuple[int, int], confident: bool | None = None,
                  threshold: float | None = None, previous_betti: tuple[int, int] | None = None) -> bool:
        """Close the current phase at ``t`` (s) with its final Betti numbers, verdict, persistence
        threshold (s) and its confirming window's Betti numbers; True if the run is over."""
        self.history.append(PhaseRecord(motion=self.motion(), betti=(int(betti[0]), int(betti[1])), t_end=t,
                                        verdict=verdict_of(confident), threshold=threshold,
                                        previous_betti=betti_pair(previous_betti)))
        self._obs = []
        m = describe_map(self.history)
        had_rw = any(p.motion == "RW" for p in self.history)
        confirmed = (self.motion() == "WF" and had_rw and bool(m.consistent)
                     and (m.confident is not False or not self.params.require_confident_map))
        self.finished = confirmed or t >= self.params.max_duration
        if not self.finished:
            self.phase_index += 1
            self.phase_start = t
        return self.finished

    def map(self):
        """The current :class:`~swarm_topo_ros.control.map_description.TopologicalMap`."""
        return describe_map(self.history)
