"""The map-level study: the final map of adaptive runs from a clustered start, on generated arenas (or D3).

One trial is one closed-loop run (:func:`swarm_topo_ros.protocol.closed_loop.run_loop`)
with the adaptive controller, the default clustered start and
``round(density x area)`` agents, on a generated arena of ``regions`` rooms
and ``holes`` holes of at least ``min_hole`` mm (or on the built-in ``d3``
with Table II's 250 agents), for at most ``max_duration`` s of sim time.
The final map is judged against the truth of the rooms the swarm covered
(:func:`swarm_topo_ros.sim.map_truth.map_truth`), claim by claim.

:func:`map_table` gives P(confident map), P(correct | confident map),
P(correct), each ``k / n`` with its Wilson 95 % interval, the median and
90th percentile of the sim time to the first confident map, the wrong
claims by kind, how often a passage was claimed where the swarm covered
two rooms or more and where it covered one, for all trials and for the unambiguous arenas apart
(:func:`swarm_topo_ros.sim.explored.arena_unambiguous`).  Pure: no rclpy.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from swarm_topo_ros import defaults
from swarm_topo_ros.control.adaptive import AdaptiveParams

from .stats import wilson_interval

__all__ = ["MapTrial", "d3_trials", "map_markdown", "map_table", "map_trials", "run_map_trial"]

#: Claim kinds a map can get wrong, in report order (docs/mapping.md).
CLAIM_KINDS = ("components", "holes", "boundaries", "passages")
#: Longest run, s (issue 20's study: at most 900 s of sim time).
MAX_DURATION = 900.0
#: Smallest hole of the generated arenas, mm: the unambiguous ones (1.25 x the resolution, 250 mm).
MIN_HOLE = defaults.EXPLORED.unambiguous_factor * defaults.EXPLORED.resolved_hole_diameter


@dataclass(frozen=True)
class MapTrial:
    """One adaptive run: arena (generator seed, rooms, holes, smallest hole in mm; ``arena_seed`` -1 = d3),
    motion seed, density as a multiple of the paper's, longest run in s, and the estimate's witness
    subsamples per window and their quorum (``TopologyParams.subsamples`` / ``subsample_quorum``) and
    whether a growing wall trace confirms (``TopologyParams.confirm_boundary_growth``) and whether a window
    with more components confirms in the interior (``confirm_merged_components``) and whether one group of
    agents fixes the interior's components (``components_from_agent_groups``) and how long a random walk
    settles before its estimates read events (``settle``, s) and which motions' windows use the walk metric
    (``walk_metric_motions``, with ``walk_links`` links per event and agent) and the adaptive policy's
    motion sequence (``AdaptiveParams.sequence``) and the largest feature floor (``max_floor``, s) and the
    shortest window the event-stream rule may choose (``window_min``, s)."""

    task_id: int
    arena_seed: int
    regions: int
    holes: int
    seed: int
    min_hole: float = MIN_HOLE
    density_factor: float = 1.0
    max_duration: float = MAX_DURATION
    subsamples: int = defaults.TOPOLOGY.subsamples
    subsample_quorum: int | None = defaults.TOPOLOGY.subsample_quorum
    confirm_boundary_growth: bool = defaults.TOPOLOGY.confirm_boundary_growth
    confirm_merged_components: bool = defaults.TOPOLOGY.confirm_merged_components
    components_from_agent_groups: bool = defaults.TOPOLOGY.components_from_agent_groups
    join_met_pieces: bool = defaults.TOPOLOGY.join_met_pieces
    settle: float = defaults.TOPOLOGY.settle
    max_encounter_dispersion: float | None = defaults.TOPOLOGY.max_encounter_dispersion
    walk_metric_motions: tuple[str, ...] = defaults.TOPOLOGY.walk_metric_motions
    walk_links: int = defaults.TOPOLOGY.walk_links
    sequence: tuple[str, ...] = AdaptiveParams.sequence
    max_floor: float | None = defaults.TOPOLOGY.max_floor
    window_min: float = defaults.TOPOLOGY.window_min


def map_trials(first_arena: int, n_arenas: int, seeds: list[int], min_hole: float = MIN_HOLE,
               max_duration: float = MAX_DURATION) -> list[MapTrial]:
    """``n_arenas`` generated arenas from generator seed ``first_arena`` up, cycling 1-3 rooms and then
    0-3 holes (arena ``k``: ``1 + k % 3`` rooms, ``(k // 3) % 4`` holes), each run with every seed."""
    out: list[MapTrial] = []
    for k in range(n_arenas):
        for s in seeds:
            out.append(MapTrial(len(out), first_arena + k, 1 + k % 3, (k // 3) % 4, s, min_hole, 1.0, max_duration))
    return out


def d3_trials(seeds: list[int], max_duration: float = MAX_DURATION, first_id: int = 0) -> list[MapTrial]:
    """Adaptive runs on the built-in D3 (Table II's 250 agents), one per seed."""
    return [MapTrial(first_id + k, -1, 2, 1, s, 0.0, 1.0, max_duration) for k, s in enumerate(seeds)]


def _arena(trial: MapTrial):
    from swarm_topo_ros.sim.arena import builtin_arena
    from swarm_topo_ros.sim.arena_generator import generate_arena

    if trial.arena_seed < 0:
        return builtin_arena("d3"), defaults.TABLE_II_AGENTS
    params = dataclasses.replace(defaults.ARENA_GENERATOR, hole_min_size=trial.min_hole)
    arena = generate_arena(trial.arena_seed, holes=trial.holes, regions=trial.regions, params=params)
    from .resolution import reference_density
    return arena, max(2, round(trial.density_factor * reference_density() * arena.geometry.area))


def run_map_trial(trial: MapTrial) -> dict:
    """Run one :class:`MapTrial`; a JSON-native record (map, truth, claims right, times in s)."""
    from swarm_topo_ros.protocol.closed_loop import run_loop
    from swarm_topo_ros.sim.arena import ArenaError
    from swarm_topo_ros.sim.explored import arena_unambiguous, hole_diameters

    rec: dict = dataclasses.asdict(trial)
    try:
        arena, agents = _arena(trial)
    except ArenaError as exc:
        return {**rec, "error": str(exc)}
    adaptive = dataclasses.replace(AdaptiveParams(), max_duration=trial.max_duration, sequence=tuple(trial.sequence))
    topology = dataclasses.replace(defaults.TOPOLOGY, subsamples=trial.subsamples,
                                   subsample_quorum=trial.subsample_quorum,
                                   confirm_boundary_growth=trial.confirm_boundary_growth,
                                   confirm_merged_components=trial.confirm_merged_components,
                                   components_from_agent_groups=trial.components_from_agent_groups,
                                   join_met_pieces=trial.join_met_pieces,
                                   settle=trial.settle,
                                   max_encounter_dispersion=trial.max_encounter_dispersion,
                                   walk_metric_motions=tuple(trial.walk_metric_motions),
                                   walk_links=trial.walk_links, max_floor=trial.max_floor,
                                   window_min=trial.window_min)
    res = run_loop(arena, agents, controller="adaptive", adaptive=adaptive, topology=topology, seed=trial.seed,
                   judge_windows=True)
    m, truth = res.map, res.explored_map
    wrong = [k for k, ok in res.claims_right.items() if not ok]
    return {**rec, "arena": arena.source, "agents": agents, "unambiguous": arena_unambiguous(arena),
            "hole_diameters": [round(d, 1) for d in hole_diameters(arena)],
            "phases": [[p.motion, list(p.betti), p.t_end, p.verdict, p.threshold,
                        None if p.previous_betti is None else list(p.previous_betti), p.n_periodic, p.n_split]
                       for p in res.phases],
            "map": m, "truth": truth, "confident": bool(m.get("confident")),
            "correct": res.map_correct_explored, "correct_stated": res.map_correct_stated, "wrong_claims": wrong,
            "barcodes": res.barcodes, "t_confident": res.t_map_confident, "sim_time": res.sim_time, "wall_time": res.wall_time}


def _cell(k: int, n: int) -> dict:
    lo, hi = wilson_interval(k, n)
    return {"k": k, "n": n, "p": k / n if n else None, "lo": lo, "hi": hi}


def _row(name: str, rs: list[dict]) -> dict:
    conf = [r for r in rs if r["confident"]]
    times = [r["t_confident"] for r in conf if r["t_confident"] is not None]
    wrong = {k: sum(k in r["wrong_claims"] for r in rs) for k in CLAIM_KINDS}
    res = [r.get("map", {}).get("hole_resolution_mm") for r in conf]
    res = [x for x in res if x is not None]
    rooms = [r.get("truth", {}).get("rooms") for r in rs]
    claimed = [r.get("map", {}).get("passages") is not None for r in rs]
    return {"set": name, "n": len(rs), "confident": _cell(len(conf), len(rs)),
            "correct_given_confident": _cell(sum(r["correct"] for r in conf), len(conf)),
            "stated_correct_given_confident": _cell(sum(bool(r.get("correct_stated")) for r in conf), len(conf)),
            "resolution_median": float(np.median(res)) if res else None,
            "correct": _cell(sum(r["correct"] for r in rs), len(rs)),
            "correct_and_confident": _cell(sum(r["correct"] for r in conf), len(rs)),
            "t_confident_median": float(np.median(times)) if times else None,
            "t_confident_p90": float(np.percentile(times, 90)) if times else None,
            "wrong_claims": wrong,
            # a passage claim where the swarm covered two rooms or more, and where it covered one
            "passage_multi_room": _cell(sum(c for c, n in zip(claimed, rooms) if n and n > 1),
                                        sum(1 for n in rooms if n and n > 1)),
            "passage_single_room": _cell(sum(c for c, n in zip(claimed, rooms) if n == 1),
                                         sum(1 for n in rooms if n == 1))}


def map_table(records: list[dict]) -> list[dict]:
    """Rows for all runs, the unambiguous arenas and the others (see the module docstring)."""
    ok = [r for r in records if "error" not in r]
    rows = [_row("all", ok)]
    amb = [r for r in ok if not r["unambiguous"]]
    if amb:
        rows += [_row("unambiguous", [r for r in ok if r["unambiguous"]]), _row("ambiguous", amb)]
    return rows


def _fmt(c: dict) -> str:
    return "-" if not c["n"] else f"{c['k']}/{c['n']} [{c['lo']:.2f}, {c['hi']:.2f}]"


def map_markdown(rows: list[dict], title: str) -> str:
    """A markdown table of :func:`map_table`'s rows under a bold ``title``."""
    lines = [f"**{title}**", "",
             "| set | runs | confident map | correct, given confident | correct | correct and confident "
             "| correct at the stated resolution, given confident | stated resolution, median (mm) "
             "| t to confident map: median / p90 (s) | wrong claims (" + " / ".join(CLAIM_KINDS) + ") "
             "| passage claimed: two rooms or more | passage claimed: one room |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        t = "-" if r["t_confident_median"] is None else f"{r['t_confident_median']:.0f} / {r['t_confident_p90']:.0f}"
        w = " / ".join(str(r["wrong_claims"][k]) for k in CLAIM_KINDS)
        res = "-" if r["resolution_median"] is None else f"{r['resolution_median']:.0f}"
        lines.append(f"| {r['set']} | {r['n']} | {_fmt(r['confident'])} | {_fmt(r['correct_given_confident'])} "
                     f"| {_fmt(r['correct'])} | {_fmt(r['correct_and_confident'])} "
                     f"| {_fmt(r['stated_correct_given_confident'])} | {res} | {t} | {w} "
                     f"| {_fmt(r['passage_multi_room'])} | {_fmt(r['passage_single_room'])} |")
    return "\n".join(lines) + "\n"
