"""The resolution datasheet: how likely one round hole is seen, against its diameter and the agent density.

One trial is a square room of side ``side`` mm with one disc-shaped hole of
diameter ``d`` mm at its centre (``d`` = 0: no hole, the false-alarm
control), ``round(density x area)`` agents under RW from a uniform start,
and the pipeline's estimate at ``t_end`` s with the shipped defaults
(``defaults.TOPOLOGY``).  The hole is *seen* when the estimate has one
component and at least one hole (b0 = 1, b1 >= 1: an extra noise loop
does not hide it), *detected* when the estimate is exactly (1, 1), and
*detected and confident* when its verdict is also ``confident``.  With no
hole, a false alarm is any b1 >= 1.  Each cell of the sheet is
``k / n`` with its Wilson 95 % interval (:func:`.stats.wilson_interval`).

:func:`resolved_diameter` is the rule that sets
``ExploredParams.resolved_hole_diameter`` from a sheet: the smallest tested
diameter from which on, at the reference density, every tested diameter has
a Wilson lower bound of P(seen) of at least ``floor`` (0.85: 39 of 40 and up).  It is applied to
tuning seeds and checked on held-out seeds (``bench/resolution_datasheet.py``,
``docs/resolution.md``).

Each trial also records the estimate's persistence threshold and the hole
resolution it states (:func:`swarm_topo_ros.topology.hole_resolution.hole_resolution`).
:func:`reference_threshold` is the calibration of that rule (the thresholds
up to which the sheet's resolution was shown), :func:`stated_check` its
test: over rooms of several sizes, are the holes at least the stated
resolution seen, and the smaller ones the ones missed?  Pure: numpy, shapely
and the simulator.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
from shapely.geometry import Point, box

from swarm_topo_ros import defaults
from swarm_topo_ros.sim.arena import Arena, builtin_arena, make_arena
from swarm_topo_ros.topology.hole_resolution import hole_resolution

from .stats import wilson_interval

__all__ = ["Trial", "hole_room", "reference_density", "reference_threshold", "resolved_diameter", "run_trial",
           "sheet", "stated_check"]


def reference_density() -> float:
    """The paper's agent density, agents per mm^2 (``density_reference_agents`` on its arena)."""
    g = defaults.ARENA_GENERATOR
    return g.density_reference_agents / builtin_arena(g.density_reference_arena).geometry.area


def hole_room(d: float, side: float = 800.0) -> Arena:
    """A ``side`` x ``side`` mm room with one disc hole of diameter ``d`` mm at its centre (none if 0)."""
    if not (0 <= d <= side - 2 * defaults.ARENA_GENERATOR.hole_clearance):
        raise ValueError(f"hole diameter {d} mm does not fit a {side} mm room with the generator's clearance")
    geom = box(-side / 2, -side / 2, side / 2, side / 2)
    if d > 0:
        geom = geom.difference(Point(0.0, 0.0).buffer(d / 2, quad_segs=64))
    return make_arena(geom, f"hole-{d:g}", f"resolution:d={d:g},side={side:g}")


@dataclass(frozen=True)
class Trial:
    """One simulation and estimate of the sheet (sizes mm, times s, density as a multiple of the reference)."""

    d: float
    density_factor: float
    seed: int
    t_end: float = 60.0
    side: float = 800.0


def run_trial(trial: Trial) -> dict:
    """Simulate and estimate one :class:`Trial`; a JSON-native record (``detected``, ``confident``, ...)."""
    from swarm_topo_ros.sim.run import simulate
    from swarm_topo_ros.topology.pipeline import estimate

    arena = hole_room(trial.d, trial.side)
    agents = max(2, round(trial.density_factor * reference_density() * arena.geometry.area))
    init = dataclasses.replace(defaults.INIT, mode="uniform")
    sim = simulate(arena, agents, trial.t_end, "RW", seed=trial.seed, init=init)
    est = estimate(sim.events, defaults.TOPOLOGY, t_end=trial.t_end, seed=trial.seed, motion="RW")
    betti = [int(b) for b in est.betti]
    hole = trial.d > 0
    return {**dataclasses.asdict(trial), "agents": agents, "betti": betti, "verdict": est.verdict,
            "threshold": float(est.threshold), "filtration_end": float(est.filtration_end),
            "resolution_mm": hole_resolution(float(est.threshold)),
            "seen": (betti[0] == 1 and betti[1] >= 1) if hole else None,
            "detected": betti == [1, 1] if hole else None,
            "false_alarm": None if hole else betti[1] >= 1,
            "confident": est.verdict == "confident"}


def _cell(k: int, n: int) -> dict:
    lo, hi = wilson_interval(k, n)
    return {"k": k, "n": n, "p": k / n if n else None, "lo": lo, "hi": hi}


def _side(r: dict) -> float:
    return float(r.get("side", Trial.side))


def sheet(records: list[dict]) -> list[dict]:
    """One row per (room side, density factor, diameter): P(seen), P(detected), P(detected and confident),
    or for d = 0 P(false alarm) and P(confident false alarm); each a Wilson cell; and the median threshold
    (s) and stated resolution (mm) where the records have them."""
    keys = sorted({(_side(r), r["density_factor"], r["d"]) for r in records})
    rows = []
    for side, f, d in keys:
        rs = [r for r in records if _side(r) == side and r["density_factor"] == f and r["d"] == d]
        n = len(rs)
        res = [r["resolution_mm"] for r in rs if r.get("resolution_mm") is not None]
        common = {"side": side, "density_factor": f, "d": d, "n": n, "agents": rs[0]["agents"],
                  "threshold_median": float(np.median([r["threshold"] for r in rs])) if "threshold" in rs[0] else None,
                  "resolution_median": float(np.median(res)) if res else None,
                  "resolution_range": [float(min(res)), float(max(res))] if res else None}
        if d > 0:
            det = [r for r in rs if r["detected"]]
            rows.append({**common,
                         "seen": _cell(sum(bool(r.get("seen")) for r in rs), n),
                         "detected": _cell(len(det), n),
                         "detected_confident": _cell(sum(r["confident"] for r in det), n),
                         "confident_miss": _cell(sum(r["betti"][1] == 0 and r["confident"] for r in rs), n)})
        else:
            fa = [r for r in rs if r["false_alarm"]]
            rows.append({**common,
                         "false_alarm": _cell(len(fa), n),
                         "false_alarm_confident": _cell(sum(r["confident"] for r in fa), n)})
    return rows


def resolved_diameter(rows: list[dict], density_factor: float = 1.0, floor: float = 0.85,
                      key: str = "seen", side: float = Trial.side) -> float | None:
    """The smallest tested diameter (mm) from which on every tested diameter, at ``density_factor`` in the
    room of ``side`` mm, has a Wilson 95 % lower bound of P(``key``: ``seen`` or ``detected``) >= ``floor``;
    None if the largest does not."""
    ds = sorted((r["d"], r[key]["lo"]) for r in rows
                if r["density_factor"] == density_factor and r["d"] > 0 and _side(r) == side)
    best = None
    for d, lo in reversed(ds):
        if lo < floor:
            break
        best = d
    return best


def reference_threshold(records: list[dict], resolved: float, density_factor: float = 1.0,
                        quantile: float = 0.95, side: float = Trial.side) -> float:
    """The persistence threshold (s) up to which a sheet showed the resolution ``resolved`` (mm): the
    ``quantile`` of the thresholds of its trials in the room of ``side`` mm at ``density_factor`` with holes
    of at least ``resolved`` (``TopologyParams.resolution_reference_threshold`` is this on the tuning seeds)."""
    thr = [r["threshold"] for r in records
           if _side(r) == side and r["density_factor"] == density_factor and r["d"] >= resolved]
    if not thr:
        raise ValueError(f"no trial in a {side:g} mm room at density x{density_factor:g} with a hole of at least "
                         f"{resolved:g} mm")
    return float(np.quantile(thr, quantile))


def stated_check(records: list[dict]) -> dict[str, dict]:
    """How the stated resolution (``resolution_mm`` of each trial with a hole) splits the trials.

    Returns, for ``at_or_above`` (hole >= the estimate's stated resolution), ``below`` and ``product``
    (hole >= ``ExploredParams.resolved_hole_diameter``): ``n``, ``seen`` / ``confident`` (Wilson cells over
    the subset) and ``right_given_confident`` ((1, 1) among the confident ones).
    """
    holes = [r for r in records if r["d"] > 0 and r.get("resolution_mm") is not None]
    subsets = {"at_or_above": [r for r in holes if r["d"] >= r["resolution_mm"]],
               "below": [r for r in holes if r["d"] < r["resolution_mm"]],
               "product": [r for r in holes if r["d"] >= defaults.EXPLORED.resolved_hole_diameter]}
    out = {}
    for name, rs in subsets.items():
        conf = [r for r in rs if r["confident"]]
        out[name] = {"n": len(rs), "seen": _cell(sum(bool(r["seen"]) for r in rs), len(rs)),
                     "confident": _cell(len(conf), len(rs)),
                     "right_given_confident": _cell(sum(r["betti"] == [1, 1] for r in conf), len(conf))}
    return out
