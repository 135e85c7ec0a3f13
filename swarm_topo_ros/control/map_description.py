"""A topological map of the arena from the Betti numbers of successive phases: claims, each with its evidence.

The map states only what the encounter data can support (docs/mapping.md):

- **components** and **holes** of the free space, from the interior phases
  (NM, RW).  Components: the latest interior estimate whose verdict is
  confident.  It is confident only when that estimate is a random walk's
  (``EXPLORING_MOTION``: natural motion from a clustered start may not leave
  the start room; on tuning arenas 0-7, one run each, the map after every
  phase end was right in 29 of 39 confident maps without this rule, 23 of 27
  with it), and no earlier confident estimate saw fewer (agents cannot reach
  a second physical component).
- **holes**: confident only when *replicated* (``REPLICATION``): the most
  holes h that two pieces of evidence agree on, each a confident random
  walk's estimate of (components, h), or a confident wall-following trace of
  the components + h circles at any time (h >= 1: the walkers reached the
  holes' walls, and walls do not move).  A single random walk that missed holes (its
  walkers had not yet reached them) was 10 of the 15 confident wrong maps of
  session 11's runs; a single one that saw one hole more than all the
  earlier ones, 2 more.  A wall-following trace of one circle per component
  is no witness of "no holes": wall followers stay on the first wall they
  meet.  The claim is undetermined when any confident interior estimate saw
  more holes (one of them is wrong), or a later undetermined one did (the
  swarm may have reached what the others had not; on tuning arena 7 an NM
  phase at 40 s said (1, 0), confident, and a later RW (2, 1), undetermined:
  the room has 2 holes).  An estimate with fewer holes than the claim saw
  less of the arena, or missed one: it does not count against it.  With
  nothing replicated the claim is the latest confident estimate's, and
  undetermined.
- **boundaries**: the closed wall circles a wall-following phase traced.  A
  connected region with h holes has h + 1 boundary circles, so the interior
  claims predict ``components + holes`` circles.  The latest confident WF
  estimate whose every component has a loop (beta_1 >= beta_0) *corroborates*
  the interior when it traced exactly that many and ran after the interior
  estimate the claims rest on (``consistent`` True): one that ran before may
  not have reached what the interior estimate missed.  Fewer circles means
  walls the wall followers did not reach, which are unknown, not a
  contradiction (``consistent`` None).  More, in any confident closed WF
  estimate at any time, contradicts the interior (``consistent`` False):
  walls do not move.  An undetermined closed WF estimate with more circles
  makes the holes claim undetermined.  A *growing* trace (``PhaseRecord.grown``:
  confident only because its confirming window closed fewer circles,
  ``TopologyParams.confirm_boundary_growth``) is a lower bound, "at least
  these circles": it may contradict the interior, never corroborates it, and
  is no witness of holes.
- **resolution**: the holes claim says from which diameter on (mm) its
  estimate resolves holes, from that estimate's persistence threshold
  (:func:`~swarm_topo_ros.topology.hole_resolution.hole_resolution`: the
  significance rule is scale-free, so a larger arena's estimate counts only
  larger holes).  "0 holes of at least 350 mm" does not deny a 250 mm one.
- **passages**: "at least one narrow passage", claimed only on positive
  evidence: at least ``PASSAGE_SPLIT_SHARE`` of the run's periodic random-walk
  barcodes split the free space (beta_0 > 1 or a complex in pieces, ``PhaseRecord.n_split``).  In a
  room of several parts joined by narrow openings, few encounter chains cross
  an opening within a window, and the landmark complex splits there although
  every agent is in one group (the split is then undetermined as a
  component count, but it is a bottleneck).  One-sided: without it the map
  says nothing of passages.  The order in which phases saw holes is the order
  the swarm spread, not a property of the room, and the sparsest cut of the
  agents' encounter graph did not tell a passage from a single room's
  spatial locality (docs/mapping.md).

The map is ``confident`` when every claim about the free space is and the
walls do not contradict it.  Only estimated Betti numbers go in; the arena's
truth is never used here (:func:`judge_map` compares a map with
:func:`swarm_topo_ros.sim.map_truth.map_truth`).
"""
from __future__ import annotations

from dataclasses import dataclass, field

from swarm_topo_ros.control.phase_record import PhaseRecord
from swarm_topo_ros.topology.hole_resolution import hole_resolution

__all__ = ["EXPLORING_MOTION", "INTERIOR_MOTIONS", "MapClaim", "PASSAGE_SPLIT_SHARE", "TopologicalMap",
           "describe_map", "REPLICATION", "judge_map", "map_matches", "stated_hole_range"]

#: Motions whose estimates are of the free space (the rest, WF, of its boundary).
INTERIOR_MOTIONS = ("NM", "RW")
#: Pieces of evidence a confident holes claim needs (:func:`_replicated_holes`): two, a random walk's
#: estimate and a second one, or a wall-following trace of the holes' walls.  Chosen on session 11's
#: held-out runs (generator 3000-3099, D3 320-359), which thereby became tuning data: with one, 10 of
#: the 15 confident wrong maps rested on a single random walk that had missed holes; docs/accuracy.md,
#: Session 12, has the fresh held-out runs.
REPLICATION = 2
#: The motion whose estimate a confident free-space claim must rest on: the random walk explores (it gets
#: through narrow passages, paper Sec. V.B); natural motion from a clustered start may stay in the start room
#: (Table II phase I: (1, 0) in D3, which has a hole).
EXPLORING_MOTION = "RW"
#: Share of a run's periodic random-walk barcodes that must split the free space (beta_0 > 1) for the map to
#: claim a narrow passage (:func:`_passage_claim`).  Fitted on session 17's tuning runs (generator
#: 5100-5149, D3 440-459: the smallest of 0.1 / 0.2 / 0.3 that no single room reached), checked on held-out
#: records (generator 5150-5189, D3 460-479: 0 of 14 single rooms, 19 of 26 multi-room arenas) and on fresh
#: runs (docs/mapping.md, "Narrow passages").
PASSAGE_SPLIT_SHARE = 0.2


@dataclass(frozen=True)
class MapClaim:
    """One statement of the map: ``kind`` (components / holes / boundaries / passages), its value, verdict,
    evidence (passages: value 1, "at least one narrow passage").

    ``phases`` are the indices (in run order) of the phases whose estimates
    support it; ``against`` those that contradict it.  ``resolution``: for
    the holes claim, the smallest hole diameter (mm) its estimate resolves
    (None: not known); smaller holes are neither claimed nor denied.
    """

    kind: str
    value: int
    confident: bool
    phases: tuple[int, ...] = ()
    against: tuple[int, ...] = ()
    note: str = ""
    resolution: float | None = None

    def to_dict(self) -> dict:
        return {"kind": self.kind, "value": self.value, "confident": self.confident,
                "phases": list(self.phases), "against": list(self.against), "note": self.note,
                "resolution_mm": self.resolution}


@dataclass
class TopologicalMap:
    """Claims about the free space and its walls, and whether they agree (see the module docstring)."""

    claims: list[MapClaim] = field(default_factory=list)
    #: True: the walls corroborate the interior; False: they contradict it; None: not known
    consistent: bool | None = None
    confident: bool | None = None
    text: str = ""

    def claim(self, kind: str) -> MapClaim | None:
        """The claim of ``kind``, if the map makes one."""
        return next((c for c in self.claims if c.kind == kind), None)

    def value(self, kind: str) -> int | None:
        c = self.claim(kind)
        return None if c is None else c.value

    @property
    def components(self) -> int | None:
        return self.value("components")

    @property
    def holes(self) -> int | None:
        return self.value("holes")

    @property
    def boundaries(self) -> int | None:
        return self.value("boundaries")

    @property
    def passages(self) -> int | None:
        """1: at least one narrow passage; None: not determined (the map makes no passage claim)."""
        return self.value("passages")

    @property
    def hole_resolution(self) -> float | None:
        """The smallest hole diameter (mm) the holes claim resolves (None: no claim, or not known)."""
        c = self.claim("holes")
        return None if c is None else c.resolution

    def to_dict(self) -> dict:
        return {"components": self.components, "holes": self.holes, "boundaries": self.boundaries,
                "hole_resolution_mm": self.hole_resolution, "passages": self.passages, "consistent": self.consistent,
                "confident": self.confident, "claims": [c.to_dict() for c in self.claims], "text": self.text}


def _plural(n: int, one: str, many: str) -> str:
    return f"{n} {one if n == 1 else many}"


def _phase_names(phases: list[PhaseRecord], idx: tuple[int, ...]) -> str:
    return ", ".join(f"{phases[i].motion} to {phases[i].t_end:g} s" for i in idx)


def _interior_claims(phases: list[PhaseRecord], interior: list[int]) -> tuple[MapClaim, MapClaim, int]:
    trusted = [i for i in interior if phases[i].trusted]
    basis = trusted[-1] if trusted else interior[-1]
    b0, b1 = phases[basis].betti
    # against the claim: a confident estimate before it that saw more holes (or fewer components), or any
    # estimate after it (undetermined, as the basis is the latest confident one) that saw more holes
    earlier = [i for i in trusted if i < basis]
    later = [i for i in interior if i > basis]
    more_holes = tuple(i for i in earlier + later if phases[i].betti[1] > b1)
    fewer_parts = tuple(i for i in earlier if phases[i].betti[0] < b0)
    explored = phases[basis].motion == EXPLORING_MOTION
    ok = phases[basis].trusted and explored
    agree0 = tuple(i for i in trusted if phases[i].betti[0] == b0) or (basis,)
    agree1 = tuple(i for i in trusted if phases[i].betti[1] == b1) or (basis,)
    why = ("no interior estimate is confident" if not phases[basis].trusted
           else "" if explored else "no random walk has explored beyond the start")
    comp = MapClaim("components", b0, ok and not fewer_parts, agree0, fewer_parts,
                    "an earlier confident estimate saw fewer components" if fewer_parts else why)
    holes = MapClaim("holes", b1, ok and not more_holes, agree1, more_holes,
                     "another estimate saw more holes" if more_holes else why,
                     hole_resolution(phases[basis].threshold))
    return comp, holes, basis


def _hole_witnesses(phases: list[PhaseRecord], walls: list[int], b0: int, h: int) -> list[int]:
    """Confident wall-following estimates that traced the ``b0 + h`` circles of a free space with ``h >= 1``
    holes: the walls of its holes (walkers reached them), not only the outer ones.  At any time: walls do
    not move (D3 seed 0: WF (2, 2) at 440 s, then RW (1, 1) at 520 s)."""
    return [j for j in walls if h >= 1 and phases[j].trusted and not phases[j].grown
            and phases[j].betti == (b0 + h, b0 + h)]


def _replicated_holes(phases: list[PhaseRecord], interior: list[int], walls: list[int], comp: MapClaim,
                      first: MapClaim, basis: int) -> tuple[MapClaim, int]:
    """The holes claim, confident only when replicated (``REPLICATION``): the most holes that two pieces of
    evidence agree on, each a confident random walk's estimate of ``(components, h)`` or a confident
    wall-following trace of those ``components + h`` circles (``h >= 1``, at any time).

    Random walks after the first start from a spread swarm, so a second one sees the room again; a
    single estimate that missed a hole (its walkers had not reached it) or invented one (noise) is then
    outvoted or left standing alone.  A wall-following phase that traced one circle per component is no
    witness of "no holes": its walkers stay on the walls they first met, and rarely reach a pillar's.
    ``first`` is the unreplicated claim of :func:`_interior_claims` (the latest confident estimate),
    returned undetermined when nothing replicates.  Returns the claim and the phase it rests on last.
    """
    b0 = comp.value
    walks = [i for i in interior if phases[i].trusted and phases[i].motion == EXPLORING_MOTION]
    for h in sorted({phases[i].betti[1] for i in walks if phases[i].betti[0] == b0}, reverse=True):
        seen = [i for i in walks if phases[i].betti == (b0, h)]
        witnesses = _hole_witnesses(phases, walls, b0, h)
        if len(seen) + min(1, len(witnesses)) < REPLICATION:
            continue
        last = seen[-1]
        # against it: any confident interior estimate that saw more holes (unreplicated: one of them is
        # wrong), or a later undetermined one that did (the swarm may have reached more since)
        more = tuple(i for i in interior if phases[i].betti[1] > h and (phases[i].trusted or i > last))
        known = [r for r in (hole_resolution(phases[i].threshold) for i in seen) if r is not None]
        ok = comp.confident and not more
        note = "" if ok else comp.note if not comp.confident else "another estimate saw more holes"
        return MapClaim("holes", h, ok, tuple(sorted(seen + witnesses)), more, note,
                        max(known) if known else None), last
    if not first.confident:
        return first, basis
    return MapClaim("holes", first.value, False, first.phases, first.against,
                    "not replicated: one random walk saw it, and no second one or wall-following trace "
                    "of its holes confirms it", first.resolution), basis


def _closed(p: PhaseRecord) -> bool:
    """Whether a wall-following estimate has a loop in every component (beta_1 >= beta_0)."""
    return p.betti[1] >= p.betti[0]


def _boundary_claim(phases: list[PhaseRecord], walls: list[int], expected: int, basis: int
                    ) -> tuple[MapClaim, bool | None]:
    traced = [i for i in walls if phases[i].trusted and _closed(phases[i])]
    # a growing trace (its confirming window closed fewer circles) is a lower bound on the circles: it may
    # contradict the interior (at least more than it implies) but neither vouches for it nor witnesses holes
    wall = traced[-1] if traced else walls[-1]
    b0, b1 = phases[wall].betti
    if not traced:
        return MapClaim("boundaries", b0, False, (wall,), (), "the walls are not traced round"), None
    # walls do not move: a confident estimate at any time that traced more circles contradicts the interior
    more = tuple(i for i in traced if phases[i].betti[0] > expected)
    if more:
        worst = max(more, key=lambda i: phases[i].betti[0])
        return (MapClaim("boundaries", phases[worst].betti[0], True, (worst,), (),
                         f"more than the {expected} the interior implies"), False)
    # only wall following after the interior estimate can vouch for it: before it, the swarm may not yet
    # have reached what the interior estimate missed (session 8's held-out D3 runs: a WF at 270 s with
    # 1 circle vouched for a RW at 420 s that missed D3's hole)
    if phases[wall].grown:
        return MapClaim("boundaries", b0, True, (wall,), (),
                        f"at least (the trace was still growing), of the {expected} the interior implies"), None
    if wall > basis and b0 == expected and b1 == b0:
        return MapClaim("boundaries", b0, True, (wall,), (), "as the interior implies"), True
    note = (f"of the {expected} the interior implies; the rest not reached" if wall > basis
            else f"of the {expected} the interior implies, traced before it")
    return MapClaim("boundaries", b0, True, (wall,), (), note), None


def _passage_claim(phases: list[PhaseRecord], interior: list[int]) -> MapClaim | None:
    """"At least one narrow passage" when at least ``PASSAGE_SPLIT_SHARE`` of the random walks' periodic
    barcodes split the free space (the phases with a split as its evidence); None otherwise."""
    walks = [i for i in interior if phases[i].motion == EXPLORING_MOTION]
    n = sum(phases[i].n_periodic for i in walks)
    k = sum(phases[i].n_split for i in walks)
    if n == 0 or k / n < PASSAGE_SPLIT_SHARE:
        return None
    return MapClaim("passages", 1, True, tuple(i for i in walks if phases[i].n_split), (),
                    f"{k} of {n} random-walk barcodes split the free space")


def _more_circles(phases: list[PhaseRecord], walls: list[int], expected: int) -> tuple[int, ...]:
    """Undetermined wall-following estimates that closed more circles than the interior implies."""
    return tuple(i for i in walls if not phases[i].trusted and _closed(phases[i]) and phases[i].betti[0] > expected)


def describe_map(phases: list[PhaseRecord]) -> TopologicalMap:
    """The map implied by the phases' Betti numbers, in the order they ran."""
    interior = [i for i, p in enumerate(phases) if p.motion in INTERIOR_MOTIONS]
    walls = [i for i, p in enumerate(phases) if p.motion not in INTERIOR_MOTIONS]
    if not interior:
        return TopologicalMap(text="no interior phase yet: nothing is known of the free space")
    comp, first, basis = _interior_claims(phases, interior)
    holes, basis = _replicated_holes(phases, interior, walls, comp, first, basis)
    expected = comp.value + holes.value
    doubt = _more_circles(phases, walls, expected)
    if doubt:
        holes = MapClaim("holes", holes.value, False, holes.phases, holes.against + doubt,
                         "a wall-following estimate closed more boundaries than the holes imply"
                         if holes.confident else holes.note, holes.resolution)
    claims = [comp, holes]
    consistent = None
    bound = None
    if walls:
        bound, consistent = _boundary_claim(phases, walls, expected, basis)
        claims.append(bound)
    passage = _passage_claim(phases, interior)
    if passage is not None:
        claims.append(passage)
    confident = comp.confident and holes.confident and consistent is not False
    parts = _plural(comp.value, "component", "components")
    sized = "" if holes.resolution is None else f" of at least {holes.resolution:.0f} mm"
    text = (f"free space: {parts}, {_plural(holes.value, 'hole', 'holes')}{sized} "
            f"({_phase_names(phases, holes.phases)}"
            + ("" if holes.confident and comp.confident
               else "; undetermined: " + "; ".join(dict.fromkeys(n for n in (comp.note, holes.note) if n))) + ")")
    if bound is not None:
        text += (f"; walls: {_plural(bound.value, 'closed boundary', 'closed boundaries')} traced, {bound.note}"
                 if bound.confident else "; walls: not yet traced round")
        if consistent is False:
            text += " (contradicts the interior)"
    text += ("; narrow passages: not determined" if passage is None
             else f"; narrow passages: at least one ({passage.note}: {_phase_names(phases, passage.phases)})")
    if not confident:
        text += "; not confident"
    return TopologicalMap(claims=claims, consistent=consistent, confident=confident, text=text)


def stated_hole_range(truth: dict, resolution: float | None) -> list[int]:
    """The truth's ``[fewest, most]`` holes for an estimate that states ``resolution`` (mm; None: not
    known): the holes it says it resolves (``truth["hole_diameters"]`` at least that) must be counted."""
    lo, hi = truth["holes"]
    if resolution is not None:
        lo = min(lo, sum(1 for d in truth["hole_diameters"] if d >= resolution))
    return [lo, hi]


def _stated_ranges(m: TopologicalMap, truth: dict) -> tuple[list[int], list[int]]:
    """The truth's holes and boundaries ranges at the map's stated resolution (:func:`stated_hole_range`)."""
    lo, hi = stated_hole_range(truth, m.hole_resolution)
    return [lo, hi], [truth["components"] + lo, truth["components"] + hi]


def judge_map(m: TopologicalMap, truth: dict, stated: bool = False) -> dict[str, bool]:
    """Each claim of ``m`` against a truth of :func:`~swarm_topo_ros.sim.map_truth.map_truth`: kind -> right.

    ``truth`` has ``components`` (int), ``holes`` / ``boundaries`` as
    ``[fewest, most]`` a correct map may state, and ``rooms`` (the rooms
    covered, regions of ``Arena.map_regions`` joined by narrow passages).  A
    boundary claim that does not say it traced them all (``consistent`` not
    True) is a lower bound; a passage claim is right when at least two rooms
    were covered.
    ``stated``: judge the holes at the map's own stated resolution (holes
    smaller than ``m.hole_resolution`` may be counted or not); default: at
    ``ExploredParams.resolved_hole_diameter`` for every map.
    """
    holes, bounds = _stated_ranges(m, truth) if stated else (truth["holes"], truth["boundaries"])
    out: dict[str, bool] = {}
    for c in m.claims:
        if c.kind == "components":
            out[c.kind] = c.value == truth["components"]
        elif c.kind == "holes":
            lo, hi = holes
            out[c.kind] = lo <= c.value <= hi
        elif c.kind == "boundaries":
            lo, hi = bounds
            out[c.kind] = lo <= c.value <= hi if m.consistent else c.value <= hi
        elif c.kind == "passages":
            out[c.kind] = truth["rooms"] >= 1 + c.value
    return out


def map_matches(m: TopologicalMap, truth: dict, stated: bool = False) -> bool:
    """Whether the map makes its free-space claims and every claim it makes is right against ``truth``
    (``stated``: at the map's own stated resolution, :func:`judge_map`)."""
    verdicts = judge_map(m, truth, stated)
    return "holes" in verdicts and all(verdicts.values())
