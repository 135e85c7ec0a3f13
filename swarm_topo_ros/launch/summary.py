"""The summary of a launched run: per-phase table, ``summary.json`` content, the phase-end barcode figure.

Pure functions of the launch options, the resolved scenario and what the
run monitor collected (``nodes/run_monitor.py``).  The phases are the
schedule's for a fixed schedule, and the ones that actually ran (as the
controller published them) for an adaptive run.
"""
from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path
from typing import Any

from swarm_topo_ros.defaults import Phase


def phases_ran(sc, mon) -> list[Phase]:
    """The phases of the run: the scenario's schedule, or (adaptive) those that ran, in order.

    An adaptive run's ended phases come from their phase-end barcodes (name,
    motion, ``window_end`` = the phase's end; contiguous from 0); a phase
    started but not ended by a barcode (a run stopped early) from the
    controller's last message for it, with its provisional ``t_end``.
    """
    if sc.controller != "adaptive":
        return list(sc.phases)
    if mon is None:
        return []
    # The phase-end barcodes first (one per ended phase, window_end = the phase's end;
    # phases are contiguous from 0), so a phase message the monitor missed loses nothing.
    out, t0 = [], 0.0
    for bc in sorted(mon.phase_end.values(), key=lambda b: float(b.window_end)):
        out.append(Phase(bc.phase, bc.motion, t0, float(bc.window_end)))
        t0 = float(bc.window_end)
    msgs = dict(mon.phases)
    if mon.finished is not None:
        msgs[int(mon.finished.index)] = mon.finished
    # then phases started but not ended by a barcode (a run stopped early)
    out += [Phase(m.name, m.motion, float(m.t_start), float(m.t_end)) for _, m in sorted(msgs.items())
            if m.name not in mon.phase_end]
    return out


def _intervals(bc: dict | None) -> list:
    if bc is None:
        return []
    return [[int(dim[1:]), b, d] for dim, bars in sorted(bc["barcode"].items()) for b, d in bars]


def tag_accounting(mon) -> tuple[dict, list[str]]:
    """The base station's tag counts for ``summary.json`` and the problems they show.

    Returns ``({"tags_admitted", "tags_excess", "tags_rejected" (reason ->
    tags), "tags_received_exceeds_published"}, problems)``.  More tags received
    than the emulator published means some did not come from its biobots
    (another writer on the domain, or repeats); admitted tags beyond the
    published ones (``tags_excess``) mean forged two-sided tags got into the map.
    """
    if mon is None:
        return {"tags_admitted": None, "tags_excess": None, "tags_rejected": None,
                "tags_received_exceeds_published": None}, []
    rejected = dict(mon.tags_rejected)
    exceeds = mon.tags_received > mon.tags_published
    problems = []
    if exceeds:
        refused = ", ".join(f"{r} {n}" for r, n in rejected.items() if n) or "none"
        problems.append(f"tags_received {mon.tags_received} > tags_published {mon.tags_published}: "
                        f"{mon.tags_received - mon.tags_published} tags did not come from the emulator's biobots "
                        f"(another writer on /encounter_tags?); refused by reason: {refused}")
    if mon.tags_excess:
        problems.append(f"{mon.tags_excess} admitted tags beyond tags_published: forged two-sided tags got into "
                        "the map (swarm-topo run --tag-auth refuses them; or SROS2 enclaves, docs/ros_graph.md)")
    return {"tags_admitted": mon.tags_admitted, "tags_excess": mon.tags_excess, "tags_rejected": rejected,
            "tags_received_exceeds_published": exceeds}, problems


def build_summary(opt, sc, mon, *, wall_time: float, step_wall: float | None, status: str, problems: list[str],
                  domain_id: int, max_lead: float, timing: dict | None = None) -> dict:
    """``summary.json``: options, per-phase results (Betti numbers of the phase-end barcodes), map, rates.

    ``opt`` is the ``LaunchOptions``, ``sc`` the resolved ``RunScenario``, ``mon``
    the run monitor (None if it never came up); times in s (wall where said).
    """
    from swarm_topo_ros.control.map_description import describe_map, judge_map, map_matches
    from swarm_topo_ros.control.phase_record import PhaseRecord, betti_pair
    from swarm_topo_ros.launch.prepare import run_tag_shards
    from swarm_topo_ros.sim.arena import load_arena
    from swarm_topo_ros.sim.explored import explored_truth
    from swarm_topo_ros.sim.map_truth import map_truth

    arena = load_arena(sc.arena)
    times, frames = mon.ground_truth() if mon is not None else (None, None)
    phases: list[dict[str, Any]] = []
    for k, ph in enumerate(phases_ran(sc, mon)):
        bc = mon.phase_record(ph.name) if mon is not None else None
        pm = mon.phases.get(k) if mon is not None else None
        periodic = mon.periodic.get(ph.name, [0, 0]) if mon is not None else [0, 0]
        betti = None if bc is None else [int(b) for b in bc["betti"][:2]]
        # what the swarm covered in the barcode's window, from the emulator's ground-truth positions
        ex = None
        if bc is not None and times is not None and frames is not None and times.size:
            ex = explored_truth(arena, times, frames, ph.motion, (float(bc["window"][0]), float(bc["window"][1])))
        phases.append({
            "name": ph.name, "motion": ph.motion, "tau_exit": ph.tau_exit, "t_start": ph.t_start, "t_end": ph.t_end,
            "betti": betti,
            "verdict": None if bc is None else bc.get("verdict") or None,
            "confidence": None if bc is None else bc.get("confidence"),
            "reasons": None if bc is None else list(bc.get("reasons", [])),
            "previous_betti": None if bc is None or not bc.get("previous_betti") else list(bc["previous_betti"]),
            "explored_truth": None if ex is None else list(ex.betti),
            "explored": None if ex is None else ex.to_dict(),
            "correct": None if ex is None or betti is None else ex.matches(betti),
            "truth": list(arena.truth(ph.motion)),
            "paper": None if sc.paper is None or k >= len(sc.paper) else list(sc.paper[k]),
            "n_events": None if bc is None else bc["n_events_window"],
            "n_events_used": None if bc is None else bc["n_events"],
            "n_landmarks": None if bc is None else bc["n_landmarks"],
            "window": None if bc is None else bc["window"],
            "persistence_threshold": None if bc is None else bc["persistence_threshold"],
            "filtration_end": None if bc is None else bc["filtration_end"],
            "intervals": _intervals(bc),
            "n_switched": None if pm is None else int(pm.n_switched),
            "n_failed": None if pm is None else int(pm.n_failed),
            # the phase's periodic barcodes and those that split the free space (the map's passage evidence)
            "n_periodic": periodic[0], "n_split": periodic[1],
        })
    sim_time = (mon.sim_time if mon is not None else None) or 0.0
    # the topological map from the phases' Betti numbers only (paper Sec. V.B), judged against the geometry
    estimated = [PhaseRecord(name=p["name"], motion=p["motion"], betti=tuple(p["betti"]), t_start=p["t_start"],
                             t_end=p["t_end"], verdict=p["verdict"], n_events=p["n_events"] or 0,
                             threshold=p["persistence_threshold"], previous_betti=betti_pair(p["previous_betti"]),
                             n_periodic=p["n_periodic"], n_split=p["n_split"])
                 for p in phases if p["betti"] is not None]
    topo_map = describe_map(estimated)
    rooms = arena.map_regions()[0]
    truth_map = map_truth(arena, None, regions=rooms)
    # the map the swarm could have made: the arena over the rooms it covered (ground-truth samples)
    explored_map = map_truth(arena, frames, regions=rooms) if frames is not None and len(frames) else None
    tags, tag_problems = tag_accounting(mon)
    return {
        "status": status, "problems": [*problems, *tag_problems],
        "scenario": sc.name, "arena": sc.arena, "agents": sc.agents, "seed": opt.seed,
        "tag_shards": run_tag_shards(opt, sc),
        "duration_s": sc.duration, "notes": list(sc.notes),
        "controller": sc.controller,
        "adaptive": None if sc.adaptive is None else {k: list(v) if isinstance(v, tuple) else v
                                                      for k, v in asdict(sc.adaptive).items()},
        "parameters": {"realtime_factor_requested": opt.realtime_factor, "dt_s": opt.dt,
                       "barcode_period_s": opt.barcode_period, "max_lead_s": max_lead,
                       "domain_id": domain_id, "record": None if opt.record is None else str(opt.record),
                       "schedule_file": None if opt.schedule is None else str(opt.schedule),
                       "extra": opt.extra},
        "phases": phases,
        "map": {**topo_map.to_dict(), "truth": truth_map, "correct": map_matches(topo_map, truth_map),
                "explored_truth": explored_map,
                "correct_explored": None if explored_map is None else map_matches(topo_map, explored_map),
                "correct_explored_stated": None if explored_map is None else map_matches(topo_map, explored_map,
                                                                                         stated=True),
                "claims_right": None if explored_map is None else judge_map(topo_map, explored_map)},
        "tags_published": None if mon is None else mon.tags_published,
        "tags_received": None if mon is None else mon.tags_received,
        **tags,
        "n_barcodes": None if mon is None else mon.n_barcodes,
        "wall_time_s": wall_time,
        "stepping_wall_time_s": step_wall,
        # startup_s, step_wall_s, barcode_latency_s (launch/timing.py), cpu_s (launch/runner.py)
        **(timing or {}),
        "sim_time_s": sim_time,
        "realtime_factor": sim_time / wall_time if wall_time > 0 else None,
        "realtime_factor_stepping": sim_time / step_wall if step_wall else None,
    }


def plot_phase_barcodes(summary: dict, path: Path) -> Path | None:
    """beta_0 / beta_1 barcodes of each phase's phase-end barcode, one column per phase."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    plot_barcode: Callable[..., None] | None
    try:
        from swarm_topo_ros.topology.plots import plot_barcode
    except ImportError:  # the topology plots are optional here
        plot_barcode = None
    phases = summary["phases"]
    if not any(p["betti"] is not None for p in phases):
        return None
    fig, axes = plt.subplots(2, len(phases), figsize=(3.6 * len(phases), 5.0), squeeze=False)
    for k, ph in enumerate(phases):
        thr = float(ph["persistence_threshold"] or 0.0)
        x_max = float(ph["filtration_end"] or 1.0)
        for dim in (0, 1):
            ax = axes[dim][k]
            bars = np.array([[b, math.inf if d == "inf" else d] for dd, b, d in ph["intervals"] if dd == dim],
                            dtype=float).reshape(-1, 2)
            got = "-" if ph["betti"] is None else ph["betti"][dim]
            title = f"{ph['name']} {ph['motion']} [{ph['t_start']:g}, {ph['t_end']:g}] s: b{dim} = {got}"
            if ph["paper"] is not None:
                title += f" (paper {ph['paper'][dim]})"
            if dim == 0 and ph.get("verdict"):
                title += f"\n{ph['verdict']} {ph['confidence']:.2f}"
                if ph.get("correct") is not None:
                    title += ", explored truth " + ("matches" if ph["correct"] else "DIFFERS")
            if plot_barcode is not None:
                plot_barcode(ax, bars, x_max, thr, title)
            else:
                for y, (b, d) in enumerate(bars):
                    ax.plot([b, x_max if not math.isfinite(d) else d], [y, y], lw=2,
                            color="tab:red" if (not math.isfinite(d) or d - b >= thr) else "0.55")
                ax.set_title(title)
                ax.set_xlabel("filtration value (s)")
            ax.title.set_fontsize(8)
    fig.suptitle(f"{summary['scenario']} on {summary['arena']}, {summary['agents']} agents: phase-end barcodes "
                 "(red: at least the largest component's feature floor; features are cut per component, "
                 "docs/significance.md)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def phase_table(summary: dict) -> str:
    """The per-phase Betti numbers next to the geometry's (and the paper's when the run is comparable to it).

    Any number of phases; the ``paper`` column only when some phase has a
    paper value (not for an adaptive run or an own schedule).
    """
    with_paper = any(p.get("paper") is not None for p in summary["phases"])
    head = ("phase", "interval (s)", "motion", "switched", "betti", "verdict") + (("paper",) if with_paper else ()) + (
        "explored", "whole arena", "events")

    def fmt(b) -> str:
        return "-" if b is None else f"({b[0]}, {b[1]})"

    rows = [head]
    for p in summary["phases"]:
        sw = "-" if p["n_switched"] is None else f"{p['n_switched']}/{p['n_switched'] + p['n_failed']}"
        verdict = "-" if p.get("verdict") is None else f"{p['verdict']} {p['confidence']:.2f}"
        ex = p.get("explored") or {}
        lo, hi = ex.get("b1_range", [None, None])
        explored = "-" if p.get("explored_truth") is None else (
            fmt(p["explored_truth"]) if lo == hi else f"({p['explored_truth'][0]}, {lo}..{hi})")
        if p.get("correct") is not None:
            explored += " ok" if p["correct"] else " WRONG"
        rows.append((p["name"], f"[{p['t_start']:g}, {p['t_end']:g}]", p["motion"], sw, fmt(p["betti"]), verdict)
                    + ((fmt(p["paper"]),) if with_paper else ())
                    + (explored, fmt(p["truth"]), "-" if p["n_events"] is None else str(p["n_events"])))
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    return "\n".join("  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows)
