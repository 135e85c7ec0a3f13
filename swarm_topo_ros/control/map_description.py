"""A topological map of the arena from the Betti numbers of successive phases.

This generalises the reasoning of the paper's Sec. V.B and conclusion:

- the first interior phase (natural motion or random walk from a clustered
  start) sees the *start region* only: its beta_1 is the holes of that region;
- a later interior phase (random walk) that finds more holes than the first
  one reveals a region the swarm could not reach at first: evidence of a
  *narrow passage* to a further region, which holds the extra holes;
- wall-following phases see the boundary: a connected region with h holes
  has h + 1 boundary components (each a circle), which cross-checks the
  interior estimate.

Phases are weighed by their verdicts (``docs/significance.md``): among the
later interior phases, an undetermined estimate is used only when no
confident one exists, so a later confident random walk's (1, 1) replaces an
earlier undetermined (2, 5).  The first interior phase is kept whatever its
verdict (it is the only view of the start region), and so is the last wall
phase: an earlier wall phase saw less of the arena (before the random walk
the swarm had walked only the start region's walls), so it cannot stand in
for a later undetermined one.  The map is ``confident`` when every phase it
rests on is, and the walls do not contradict the interior.

Only estimated Betti numbers go in; the arena's truth is never used here
(:func:`map_matches` compares a description with ``Arena.truth_map``).
"""
from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class PhaseBetti:
    """The estimate that ended one phase: its motion (NM/WF/RW), (beta_0, beta_1), end time (s), verdict.

    ``confident`` is the estimate's verdict (True: "confident", False:
    "undetermined", None: not known, weighed as confident).
    """

    motion: str
    betti: tuple[int, int]
    t_end: float = 0.0
    confident: bool | None = None

    @property
    def trusted(self) -> bool:
        """Whether the verdict does not say undetermined."""
        return self.confident is not False


@dataclass
class TopologicalMap:
    """Regions (start region first) with their holes, passages, and the boundary check."""

    regions: list[dict] = field(default_factory=list)
    passages: int = 0
    boundary_components: int | None = None
    consistent: bool | None = None
    text: str = ""
    confident: bool | None = None

    def to_dict(self) -> dict:
        return {"regions": self.regions, "passages": self.passages,
                "boundary_components": self.boundary_components, "consistent": self.consistent,
                "confident": self.confident, "text": self.text}


def _holes(n: int) -> str:
    return "simply connected" if n == 0 else ("1 hole" if n == 1 else f"{n} holes")


def _weighed(phases: list[PhaseBetti]) -> list[PhaseBetti]:
    """The confident phases if there is one, else all (see the module docstring)."""
    trusted = [p for p in phases if p.trusted]
    return trusted or phases


def describe_map(phases: list[PhaseBetti]) -> TopologicalMap:
    """The map implied by the phases' Betti numbers, in the order they ran."""
    interior = [p for p in phases if p.motion in ("NM", "RW")]
    walls = [p for p in phases if p.motion == "WF"]  # the last one counts, whatever its verdict
    if not interior:
        return TopologicalMap(text="no interior phase yet: nothing is known of the regions")
    first = interior[0].betti[1]
    later_phases = _weighed(interior[1:])
    later = max((p.betti[1] for p in later_phases), default=first)
    used = [interior[0], *later_phases, *walls[-1:]]
    regions = [{"holes": first}]
    passages = 0
    if later > first:
        regions.append({"holes": later - first})
        passages = 1
    total_holes = sum(r["holes"] for r in regions)
    boundary = walls[-1].betti[0] if walls else None
    consistent = None if boundary is None else (boundary == total_holes + 1 and walls[-1].betti[1] == boundary)
    if passages:
        text = (f"{len(regions)} regions joined by a narrow passage: the start region is "
                f"{_holes(regions[0]['holes'])}, the region beyond the passage has {_holes(regions[1]['holes'])}")
    else:
        text = f"one region, {_holes(regions[0]['holes'])}"
    if boundary is not None:
        text += (f"; the walls form {boundary} closed boundar{'y' if boundary == 1 else 'ies'}"
                 + (" (consistent)" if consistent else " (inconsistent with the interior estimate)"))
    confident = all(p.trusted for p in used) and consistent is not False
    if not all(p.trusted for p in used):
        text += "; not confident (rests on an undetermined phase)"
    return TopologicalMap(regions=regions, passages=passages, boundary_components=boundary,
                          consistent=consistent, text=text, confident=confident)


def map_matches(m: TopologicalMap, truth: dict) -> bool:
    """Whether a map has the true regions (holes of each, start region first) and passage count."""
    return ([r["holes"] for r in m.regions] == [r["holes"] for r in truth["regions"]]
            and m.passages == truth["passages"] and m.consistent is not False)
