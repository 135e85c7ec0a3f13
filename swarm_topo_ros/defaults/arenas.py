"""Sizes of the built-in arenas and the numbers of the random arena generator, mm."""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class ArenaSizes:
    """Sizes of the built-in arenas, mm (paper Figs. 6 and 9 give shapes, not sizes).

    The octagons are as small as "order of 1 m across" allows, so the swarm
    covers them in the paper's 80-100 s, and the hole is large against the
    corridor (the values' history: docs/defaults_history.md).
    """

    #: D1 and D2: apothem (centre to side) of the outer regular octagon (500 mm across).
    octagon_apothem: float = 250.0
    #: D2: apothem of the central octagonal hole (280 mm across, corridor
    #: 110 mm): case 2 is 5/5 at 140, 2/5 at 120.
    hole_apothem: float = 140.0
    #: D3: apothem of each of the two octagons (left plain, right with hole): the same octagons as
    #: D1/D2; D3 is 1.06 m across.
    d3_apothem: float = 250.0
    #: D3: apothem of the hole of the right octagon (140 = D2's hole).
    d3_hole_apothem: float = 140.0
    #: D3: width of the passage between the octagons (a few body widths).
    d3_passage_width: float = 50.0
    #: D3: length of the passage (gap between the two octagons' facing sides): keeps D3 within ~1 m across.
    d3_passage_length: float = 60.0
    #: A passage narrower than this separates two regions in the ground-truth
    #: map (Arena.truth_map), mm: twice D3's passage width.
    narrow_passage: float = 100.0


ARENA_SIZES = ArenaSizes()


@dataclass(frozen=True)
class ArenaGeneratorParams:
    """The seeded random arena generator (sim/arena_generator.py), mm and s.

    Generated arenas are rooms (convex or concave outer shapes) with holes,
    optionally several rooms ("regions") joined by narrow straight passages.
    The clearances are chosen so that the ground truth of the geometry
    (Arena.truth_interior, Arena.truth_map) is unambiguous and the motion
    model works in every generated arena.
    """

    #: Smallest and largest extent (bounding-box side) of an arena, mm: the
    #: paper's "order of 1 m" rooms, from D1's 0.5 m down a little to 3 x D1.
    size_min: float = 400.0
    size_max: float = 1600.0
    #: A random size is drawn from [max(size_min, smallest that fits x this), size_max]:
    #: 15 % more room than the tightest fit so the random shapes rarely need redrawing.
    size_margin: float = 1.15
    #: Most holes and regions per arena (the brief: 0-3 holes, 1-3 regions).
    max_holes: int = 3
    max_regions: int = 3
    #: Regions when none is asked for: one room (multi-room arenas only on request).
    default_regions: int = 1
    #: Smallest width of a hole (diameter of its largest inscribed disc), mm:
    #: ~4 encounter thresholds, so agents on opposite sides never meet across it.
    hole_min_size: float = 100.0
    #: Largest nominal hole width as a fraction of its room's smaller side.
    hole_max_fraction: float = 0.4
    #: Clearance between two holes and between a hole and any wall, mm.  Must
    #: exceed ArenaSizes.narrow_passage (100 mm) or the truth map's opening
    #: cuts the corridor and merges the hole with the wall; 120 keeps a 20 mm margin.
    hole_clearance: float = 120.0
    #: Extra room (mm) the packing rule asks for beyond the tightest fit of
    #: the smallest holes, so a feasible request has room to place holes at random.
    fit_slack: float = 20.0
    #: Width of the passages between regions, mm: a few body widths (8 mm),
    #: D3's 50 mm in the middle, always below ArenaSizes.narrow_passage.
    passage_width_min: float = 40.0
    passage_width_max: float = 60.0
    #: Length of the passages (gap between two regions), mm: around D3's 60 mm.
    passage_length_min: float = 40.0
    passage_length_max: float = 80.0
    #: Wall kept on each side of a passage mouth before the room's next corner, mm.
    port_margin: float = 30.0
    #: Smallest side of a region without holes, mm: wider than
    #: ArenaSizes.narrow_passage so the truth map keeps it as a region, and
    #: room for a passage mouth (passage_width_max + 2 x port_margin).
    region_min_size: float = 160.0
    #: Narrowest arm of an L/T/U room, mm: above narrow_passage (100 mm) so
    #: the truth map does not split a room at its arms.
    arm_min: float = 130.0
    #: Narrowest notch of an L/T/U room, mm: agents on both sides of the
    #: notch (>= 80 mm apart) never meet across it (threshold 25 mm).
    notch_min: float = 60.0
    #: Aspect range of rectangular holes and of elongated bars (long / short side).
    rect_aspect: tuple[float, float] = (1.0, 1.6)
    bar_aspect: tuple[float, float] = (2.2, 3.5)
    #: Vertices of a disc (hole) approximated by a regular polygon.
    disc_vertices: int = 32
    #: Smallest aspect (short / long side) of a room's bounding box.
    room_aspect_min: float = 0.5
    #: Draws of one arena before giving up (each takes a few ms; the
    #: last ones prefer rectangular rooms and the smallest holes).
    max_tries: int = 120
    #: Random positions tried per hole before the draw is redrawn.
    hole_tries: int = 40
    #: Study scenarios of generated arenas: agents = density x area, the
    #: density of the paper's cases, 150 agents on the built-in D2.
    density_reference_agents: int = 150
    density_reference_arena: str = "d2"
    #: Simulated time of a generated-arena scenario, s: a random walk from a
    #: uniform start spreads sqrt(4 D t) with D = v l* / 2 = 225 mm^2/s, i.e.
    #: ~330 mm in 120 s, the half-width of a 0.6 m room; RW from a uniform
    #: start explores a 1 m room within ~2 minutes.
    duration: float = 120.0
    #: Generator seeds from this one up are held out for reporting; tune on
    #: the seeds below it.
    heldout_first_seed: int = 1000


ARENA_GENERATOR = ArenaGeneratorParams()
