"""The encounter-complex pipeline's defaults and the explored-region truth it is judged against."""
from __future__ import annotations

from dataclasses import dataclass

from .paper import MOTION

#: The persistence threshold (s) up to which the resolution datasheet's 200 mm holds (its tuning trials' 95th
#: percentile with the walk metric, session 23): ``TopologyParams.resolution_reference_threshold`` and the
#: default ``max_floor``, one number.
REFERENCE_THRESHOLD = 3.556


@dataclass(frozen=True)
class TopologyParams:
    """The encounter-complex pipeline (paper Sec. IV, V.A).

    Every default below was chosen by bench/accuracy_sweep.py (tables in
    docs/topology.md; the values' history in docs/defaults_history.md); one
    setting serves every case and seed.
    """

    #: Events used as witnesses, subsampled from the window (paper: 3000);
    #: None = every event of the window.  (A 40 s window holds < 3000 events
    #: on D1/D2, so this only bites on D3.)
    n_events: int | None = 3000
    #: Landmarks chosen by maxmin (paper: 100).  200: D3 has twice the area of
    #: D1/D2 and needs the same landmark spacing (Table II phase IV 4/5, 1/5 at 100).
    n_landmarks: int = 200
    #: Lazy witness parameter nu (0, 1 or 2; javaPlex's default is 1).  2: the
    #: landmark complex fills small sampling gaps (5/5 on cases 1-3).
    nu: int = 2
    #: Time window, s: only events in the last ``window`` seconds before the
    #: estimate are used.  The event metric is space-time (d >= |t_i - t_j|),
    #: so long windows thicken the point cloud in time and small holes fade
    #: (30-50 s give 5/5 on cases 1-3, 80 s 0-3/5).  None = every event.
    window: float | None = 40.0
    #: Window from the event stream (new): the window actually used is
    #: ``window_agent_events`` times the mean time between two events of one
    #: agent (tau_a = agents seen x span / (2 x events), s, over the longest
    #: window above), clamped to [``window_min``, ``window``]: long enough
    #: that each agent's chain links that many events (the metric needs
    #: them), short enough that the space-time slab stays thin against the
    #: holes (a 40 s slab hid 200 mm holes that 10-20 s resolve: gen-2/3 in
    #: docs/significance.md).  None = always the whole ``window``.
    window_agent_events: float | None = 8.0
    #: Shortest window the event-stream rule may choose, s.  20 s was judged on 100 fresh held-out maps
    #: against a rule written first and not adopted: 68 confident maps against 62, but 63/68 right against
    #: 60/62, and 80 correct maps against 89 (the thicker slab fades 250-300 mm holes; docs/accuracy.md
    #: "Session 27").
    window_min: float = 10.0
    #: Estimates under these motions read no events from the first ``settle`` s of their phase (s; 0 = from
    #: the phase start).  A random walk starts where the wall followers left the agents, on the walls, and
    #: until they have spread from them the encounter cloud is a ring along the walls: a loop that is the
    #: boundary, not a hole (session 18's tuning runs: 76 % of one-room hole-free RW barcodes in a phase's
    #: first 30 s had beta_1 > 0, 51 % at 30-60 s, 22-26 % later).  Random walkers spread by
    #: sqrt(4 D t) with D = v l* / 2 (about 225 mm^2/s for the paper's model, ../shared/topology-notes.md),
    #: so they are one resolution (200 mm) from the walls after about 45 s.  Not the default: a pilot at 45 s
    #: on tuning maps (docs/accuracy.md "Session 19") made 2 of 6 confident maps wrong (a passage claimed in
    #: one room, from the short windows just after the settling time) and gained none; and Table II's RW
    #: phase III (80 s on D3, windows of about 34 s) would have no room left for a confirming window.
    settle: float = 0.0
    #: The motions ``settle`` applies to (the random walk, which always follows wall following).
    settle_motions: tuple[str, ...] = ("RW",)
    #: The event-stream window also grows (up to ``window``) until it holds
    #: at least this many events: sparse swarms (150 agents clustered, NM)
    #: give ~600 events in 11 s, too few for 200 landmarks.  3000 (= n_events):
    #: docs/significance.md.
    window_min_events: int = 3000
    #: Motions whose estimates always use the whole ``window``: under WF the
    #: swarm maps wall rings, 1-D loops that agent chains must close all the
    #: way round; at the event-stream window (12-15 s) D2's outer ring gave
    #: no H1 bar at all (case 4: 0/4), at 40 s it closes.
    full_window_motions: tuple[str, ...] = ("WF",)
    #: Motions that map the boundary: an estimate with fewer loops than
    #: components is undetermined (every component of a boundary is a closed
    #: curve; topology/significance.py ``check_boundary``).
    boundary_motions: tuple[str, ...] = ("WF",)
    #: Feature floor: a bar (H1, or a finite H0 bar) can be a feature only if
    #: its length is at least this fraction of its component's filtration
    #: end (topology/significance.py).  Chosen on generated arenas with seeds
    #: < 1000 and the paper's cases on seeds 0-19 (bench/significance_rules.py;
    #: held-out results in docs/significance.md).  Was 0.25 alone, which
    #: missed every hole smaller than a quarter of a large room's range.
    min_persistence_fraction: float = 0.14
    #: Largest feature floor of an interior (not wall-following) estimate, s: a component's floor is
    #: ``min_persistence_fraction`` of its filtration end or this, whichever is smaller.  The scale-free
    #: floor grows with the room (its filtration end, the metric diameter) while a hole's bar does not (docs/resolution.md "Arena size"), so a large room's
    #: estimate cannot count holes a small room's resolves; a floor in absolute time keeps the spatial
    #: resolution.  3.556 s = ``resolution_reference_threshold``, the floor up to which the resolution
    #: datasheet measured its 200 mm (not fitted anew).  Adopted on fresh held-out maps against a rule
    #: written first (generator 5450-5509, D3 600-619: docs/accuracy.md "Session 26").  None = the
    #: scale-free floor alone (before session 26).
    max_floor: float | None = REFERENCE_THRESHOLD
    #: A feature must be at least this many times longer than the next bar
    #: below it: the features are the bars above the lowest such gap (any
    #: number of them; the old gap rule admitted one).  Chosen as above.
    feature_gap: float = 1.5
    #: Ambiguity ratio around both tests: a cut that passes or fails the
    #: floor or the gap by less than this factor is undetermined.  Chosen as above.
    ambiguity_band: float = 1.1
    #: A result needs its features in the disjoint window just before as well
    #: (fresh events on the same environment: noise loops of the space-time
    #: cloud do not repeat, holes do); otherwise it is undetermined.
    confirm_previous_window: bool = True
    #: Under the ``boundary_motions`` (WF), a confident previous window whose Betti numbers are no larger
    #: than the current one's also confirms it (topology/significance.py ``confirm``): the wall trace of a
    #: wall-following swarm only grows.  Such an estimate is a *growing trace*, a lower bound on the
    #: boundary circles (``grown_trace``; the map reads it as "at least", docs/mapping.md).  False: the same
    #: Betti numbers, as for the interior.  Default since session 16: Table II phase IV confident and right
    #: 0 -> 16/40 (held out 7100-7139), 0 -> 7/20 (set 2) and 3 -> 15/40 (fresh 7040-7079), every new
    #: confident estimate right; the final maps of 70 fresh held-out adaptive runs identical
    #: (docs/accuracy.md "Session 16").
    confirm_boundary_growth: bool = True
    #: Interior (NM / RW): a previous window with the same loops and *more* components also confirms
    #: (topology/significance.py ``confirm``).  Agents in separate physical components never meet, so the
    #: encounter complex cannot join them: components the previous window had and this one lacks were
    #: sub-swarms that mixed since (or had not met), not walls, and the previous window's doubt about
    #: them (``REASON_SOCIAL``) is no doubt about this window.  Its loops must still recur, and any other
    #: doubt of the previous window still counts.  False: the same Betti numbers in both windows.  Not the
    #: default: on the tuning maps of docs/accuracy.md "Session 17" it made more interior barcodes confident
    #: but no more maps (generated 23 -> 24 of 50, D3 16 -> 15 of 20) and D3's phase ends less precise.
    confirm_merged_components: bool = False
    #: Witness subsamples per window: each window is estimated on this many seeded subsamples (its
    #: witnesses and first landmark) and takes the Betti numbers that ``subsample_quorum`` of them give;
    #: only the ambiguity band may doubt a voting subsample (topology/significance.py ``vote``).  1 = one
    #: subsample judged by the band (the default).  Measured on generated arenas 600-699 (tuning) and
    #: 8000-8099 (held out), docs/accuracy.md "Session 15": on the held-out arenas a majority of 3-7 gives
    #: 74-75 confident estimates of 100 where one gives 64, but 0.96 precision where one gives 0.98; 5 of 7
    #: gives 69 at 0.99, for 5-7 window estimates each.  Not the default: neither meets issue 20's 0.80 / 0.98.
    subsamples: int = 1
    #: Votes a window's Betti numbers need, of ``subsamples``; None = a majority (subsamples // 2 + 1).
    subsample_quorum: int | None = None
    #: Density filtration of the witnesses (topology/density.py; Carlsson et al. 2008, Dirafzoon &
    #: Lobaton 2014): the witnesses and landmarks are drawn from the ``density_keep`` fraction of the
    #: window's kept events with the smallest distance to their ``density_k``-th nearest event; distances
    #: stay those of the whole window's graph.  None = every kept event (the default).  Not the default:
    #: on the tuning arenas 600-699 p 0.6-0.9 and k 5-40 all gave fewer confident estimates (19-48 of 100
    #: against 63) and lower precision (0.37-0.90 against 0.98), docs/accuracy.md "Session 19".
    density_keep: float | None = None
    #: The neighbour whose distance measures an event's density (``density_keep``).
    density_k: int = 15
    #: Fewer kept events than this in the window: undetermined.
    min_events: int = 200
    #: Fewer kept events per landmark than this: undetermined.
    min_events_per_landmark: float = 2.0
    #: Confidence cap of an estimate with too few events.
    low_data_confidence: float = 0.1
    #: Event-graph components holding fewer than this fraction of the window's
    #: events are dropped before witnesses and landmarks are chosen (new, was
    #: effectively 0): isolated pairs of agents give tiny components that are
    #: true infinite H0 bars of the complex but not components of the arena
    #: (they gave b0 = 2..6 on case 1).  The two boundary rings of D2 under WF
    #: each hold > 25 % of the events.
    min_component_fraction: float = 0.05
    #: Apply the persistence rule to each connected component of the landmark
    #: complex with that component's own filtration range (new): a component
    #: that never connects to another is a separate space, and the inner ring
    #: of D2 (WF) is about half the metric size of the outer one, so its hole
    #: is short against the global range (0.05-0.3 vs 0.2-0.4 per component).
    per_component: bool = True
    #: Interior (RW / NM) estimates: beta_0 may not exceed the groups of agents whose encounters over
    #: the window and its confirming window do not join them, or the estimate is undetermined
    #: (topology/agent_groups.py, significance.check_components: agents that met share a component of
    #: free space).  A physical argument, no fitted number; False = the rule of before (measurements).
    physical_components: bool = True
    #: Interior: when the agents seen in the window form one group (they all met, directly or through
    #: others, ``physical_components``) and the landmark complex is connected, the explored free space
    #: is one component, known from the encounters themselves: the finite H0 bars are not judged (a long
    #: one is a bottleneck of the metric, e.g. a narrow door crossed by few agents in the window, not a
    #: second component) and the estimate is (1, b1) with b1 and the verdict from its H1 bars alone
    #: (topology/significance.py ``known_components``).  False: H0 is judged and beta_0 > 1 with one
    #: group is undetermined (``REASON_SOCIAL``).  Not the default: on the tuning maps of docs/accuracy.md
    #: "Session 17" two confident maps became wrong (generated 23/23 -> 22/24 right): a split also
    #: signals a swarm not yet spread, and without it random walks agree early on missed holes.
    components_from_agent_groups: bool = False
    #: Interior: a landmark complex in *pieces* (components of the complex, i.e. of the window's event
    #: graph: sub-swarms that did not meet inside the window, common in the 10 s windows of dense
    #: multi-room swarms) whose agents met earlier in the run is one component of the free space per
    #: group of agents, and its loops are the pieces' loops, each piece judged on its own scale as any
    #: component is (topology/significance.py ``check_components``).  Only when every excess component
    #: is such a piece (no finite H0 feature: a split inside a connected complex stays undetermined, see
    #: ``components_from_agent_groups``).  A hole between two pieces is seen by neither, so pieces are a
    #: lower bound on the holes: pieces with no loop at all are undetermined (``REASON_PIECES_NO_LOOP``;
    #: on the tuning maps of docs/accuracy.md "Session 21", generator 5116, two such (1, 0) random walks
    #: made "0 holes" confident next to a 250 mm hole).  False: more pieces than groups is undetermined
    #: (``REASON_SOCIAL``).  Default since session 21: on fresh held-out maps (generator 5290-5339, D3
    #: 520-539, adaptive, clustered start) 21 -> 27 of 50 generated maps confident, every confident map
    #: right at its stated resolution in both arms, the same two wrong at 200 mm; D3 16/20 either way.
    join_met_pieces: bool = True
    #: Interior: an estimate is undetermined while the swarm is not evenly spread over what it explores:
    #: the agents' encounter counts over the last ``spread_span`` s of the phase have a variance more than
    #: this many times their mean (Fisher's index of dispersion; topology/spread.py,
    #: ``REASON_UNEVEN``).  None = off.  After a clustered start the density stays uneven for hundreds of
    #: seconds and the holes of the sparse part are missed by confident estimates.  Not the default: 3.5
    #: (fitted per estimate on tuning arenas 600-659) made every confident held-out map right (generator
    #: 5290-5339 and D3 520-539: 28 of 28, 41 of 43 before) but left fewer of them (41 -> 28 right at
    #: 200 mm): the random walks do not even out within 900 s (docs/accuracy.md "Session 22").
    max_encounter_dispersion: float | None = None
    #: The span of ``max_encounter_dispersion``'s counts, s (ending at the window's end, not before the phase).
    spread_span: float = 30.0
    #: Motions whose windows use the walk metric (topology/event_graph.py): the link between two events of
    #: one agent weighs the random walk's rms displacement over the time between them (over its speed), not
    #: that time, so a sparse part of the swarm, where agents go long without a meeting, is not stretched.
    #: ("RW",), the default since session 24: the random walk's windows use it, the other motions' the time
    #: metric (the metric models a run-and-tumble walk, which WF and NM are not).  Chosen on tuning
    #: arenas 600-659 (per estimate: more confident at the same precision); judged on held-out data twice:
    #: session 23 (per estimate 8100-8159 passed; maps 5340-5389 failed its rule by one wrong map) and session
    #: 24 against a rule on rates written first (generator 5390-5449: 33 -> 41 of 60 confident maps, 29 -> 37
    #: right at 200 mm; D3 580-599: 12 -> 20 of 20 correct and confident; docs/accuracy.md "Session 24").
    #: () = the time metric everywhere.
    walk_metric_motions: tuple[str, ...] = ("RW",)
    #: The walk metric's mean run duration, s: Table I's mean segment length over the central zone's speed
    #: (30 mm / 15 mm/s = 2 s: derived, not fitted).
    walk_tau: float = MOTION.segment_length / MOTION.central.speed
    #: Later events of the same agent each event is linked to under the walk metric (the metric is concave
    #: in time, so a direct link can be shorter than the chain through the events between).
    walk_links: int = 1
    #: The persistence threshold (s) up to which the resolution datasheet's ``resolved_hole_diameter``
    #: holds: the 95th percentile of the thresholds of its tuning trials at the paper's density (seeds
    #: 0-39, 800 mm room, holes 200-400 mm, 160 trials) with the default metric: 3.556 s with the walk
    #: metric (session 23; 4.16 s, median 3.63 s, with the time metric).  An interior estimate with a
    #: larger threshold resolves proportionally larger holes only (topology/hole_resolution.py; a fit,
    #: checked on held-out seeds and arena sizes in docs/resolution.md).
    resolution_reference_threshold: float = REFERENCE_THRESHOLD


TOPOLOGY = TopologyParams()


@dataclass(frozen=True)
class ExploredParams:
    """What the swarm could have seen: the explored-region truth (sim/explored.py).

    The simulator knows every position; the explored region of a window is
    the union of the discs of radius ``radius`` swept by the agents over the
    window, inside the arena.  Its topology (or, under WF, that of the walked
    part of each wall ring) is what an estimate of that window is judged
    against.  Used for evaluation only: the mapper never sees positions.
    """

    #: Radius of the swept discs, mm: the encounter threshold T_e (two agents
    #: closer than this meet), so a place is explored if an agent passed
    #: within one encounter distance of it.
    radius: float = 25.0
    #: Positions are sampled every this many seconds, s: 15 mm of random
    #: walk or 10 mm of wall following, well under the disc radius, so the
    #: swept band has no gaps between samples.
    sample_period: float = 1.0
    #: A gap in the explored region counts as a hole only if its area is at
    #: least that of a disc of this diameter, mm: the arena generator's
    #: smallest obstacle (100 mm); smaller gaps between swept bands are
    #: sampling gaps, not places an encounter complex can resolve.
    min_hole_diameter: float = 100.0
    #: Holes at least this large (area of a disc of this diameter, mm) must
    #: be found: the map's resolution.  From the resolution datasheet
    #: (docs/resolution.md, ``bench/resolution_datasheet.py``): at the paper's
    #: density (RW, uniform start, t = 60 s) a round hole of 200 mm is seen in
    #: 39/40 held-out runs and every larger one in 40/40, the smallest diameter
    #: with a Wilson lower bound >= 0.85 from it on (250 mm at half and twice
    #: the density).  A hole between ``min_hole_diameter`` and this may be
    #: reported or not: both count as correct (:meth:`ExploredTruth.matches`).
    resolved_hole_diameter: float = 200.0
    #: An arena is *unambiguous* (its truth settles a hole count) when every hole is at least this
    #: many times ``resolved_hole_diameter`` (area-equivalent diameter), or it has none: clear of the
    #: "may or may not be seen" band below the resolution and of its edge (issue 20's rule, 250 mm).
    #: Accuracy tables report such arenas apart (:func:`swarm_topo_ros.sim.explored.arena_unambiguous`).
    unambiguous_factor: float = 1.25
    #: A room (region of ``Arena.map_regions``) counts in the truth of a run's final map when at least this
    #: fraction of it lay within ``radius`` of an agent during the run (sim/map_truth.py).  A choice, not a
    #: fit: at the end of the 108 tuning and held-out adaptive runs every room was covered to 1.00
    #: (docs/mapping.md); it keeps a room seen only at its door out of the truth of a run stopped early.
    region_coverage: float = 0.5
    #: A walked arc of a wall ring counts (as one component) only if at least
    #: this long, mm: four disc radii, one agent's few seconds on the wall.
    min_arc_length: float = 100.0
    #: A wall ring counts as a closed circle when no unwalked stretch of it
    #: is longer than this, mm (two disc radii: a gap one agent's encounter
    #: disc would bridge); otherwise each walked arc is a segment.
    max_ring_gap: float = 50.0
    #: Explored components smaller than this fraction of the explored area
    #: are dropped (the area analogue of TopologyParams.min_component_fraction).
    min_component_fraction: float = 0.05
    #: Spacing of the sample points along each wall ring, mm.
    ring_step: float = 5.0


EXPLORED = ExploredParams()
