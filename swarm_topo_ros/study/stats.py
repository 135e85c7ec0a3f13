"""Wilson intervals, aggregation of study records into tables, minimum search (pure)."""
from __future__ import annotations

import json
import math
import re
from collections import Counter, defaultdict

from swarm_topo_ros.defaults import EXPLORED

#: z of a two-sided 95% normal interval.
Z95 = 1.959963984540054

#: Phase label of a single-phase scenario and of the all-phases summary row.
NO_PHASE = "-"
ALL_PHASES = "all"


def wilson_interval(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion k/n (95% for the default z).

    Returns (0, 1) for n = 0.
    """
    if n < 0 or k < 0 or k > n:
        raise ValueError(f"need 0 <= k <= n, got k={k}, n={n}")
    if n == 0:
        return 0.0, 1.0
    p = k / n
    z2 = z * z
    den = 1.0 + z2 / n
    centre = (p + z2 / (2 * n)) / den
    half = z * math.sqrt(p * (1.0 - p) / n + z2 / (4 * n * n)) / den
    # clamp rounding: the interval always holds p (lo = 0 exactly at k = 0, hi = 1 at k = n)
    return max(0.0, min(p, centre - half)), min(1.0, max(p, centre + half))


def _key(params: dict) -> str:
    return json.dumps(params, sort_keys=True)


def with_all_phases(records: list[dict]) -> list[dict]:
    """``records`` plus, for multi-phase scenarios, one ``phase='all'`` record per run and setting.

    Such a record is correct iff every phase of that run and setting is.
    """
    groups: dict[tuple, list[dict]] = defaultdict(list)
    for r in records:
        if r.get("phase") not in (None, ALL_PHASES):
            groups[(r["scenario"], r["agents"], r["seed"], _key(r["parameters"]))].append(r)
    extra = []
    for rs in groups.values():
        rs = sorted(rs, key=lambda r: r["phase_index"])
        paper = [r["correct_vs_paper"] for r in rs]
        extra.append({**{k: rs[0][k] for k in ("scenario", "agents", "seed", "parameters", "arena", "duration")},
                      "phase": ALL_PHASES, "phase_index": len(rs),
                      "betti": [r["betti"] for r in rs], "truth": [r["truth"] for r in rs],
                      "correct": all(r["correct"] for r in rs),
                      "paper_betti": [r["paper_betti"] for r in rs],
                      "correct_vs_paper": None if any(p is None for p in paper) else all(paper)})
    return list(records) + extra


def _phase(r: dict) -> str:
    return NO_PHASE if r.get("phase") is None else r["phase"]


def _phase_order(records: list[dict]) -> dict[tuple[str, str], tuple]:
    order: dict[tuple[str, str], tuple] = {}
    for r in records:
        order.setdefault((r["scenario"], _phase(r)), (r["phase_index"],))
    return order


def aggregate(records: list[dict], base_agents: dict[str, int], base_topology: dict,
              sweeps: dict[str, list]) -> list[dict]:
    """P(correct) rows: one per (axis, scenario, phase, reference, value).

    Args:
        records: run records (see :func:`~swarm_topo_ros.study.tasks.run_task`).
        base_agents: scenario -> agents of the base setting.
        base_topology: topology parameters of the base setting (a dict).
        sweeps: axis -> swept values.  Axis ``"base"`` (value None) is always
            produced: the base setting alone.

    A record counts for axis X at value v iff X = v and every other axis is
    at its base value.  ``reference`` is ``truth`` (geometry) for every row,
    plus ``paper`` rows for scenarios where the paper's numbers differ from
    the truth in some phase.  Multi-phase scenarios get an ``all`` row.

    Returns:
        dicts with axis, scenario, phase, reference, value, k, n, p, lo, hi
        (p is None when n = 0), ordered by axis, scenario, phase, value.
    """
    recs = with_all_phases(records)
    order = _phase_order(recs)
    scen_order = list(dict.fromkeys(r["scenario"] for r in recs))
    paper_differs = {r["scenario"] for r in recs
                     if r.get("paper_betti") is not None and r["paper_betti"] != r["truth"]}
    base_key = _key(base_topology)
    wanted: list[tuple[str, object, str]] = [("base", None, base_key)]  # axis, value, params key (None: any)
    for axis, values in sweeps.items():
        for v in values:
            if axis == "agents":
                wanted.append((axis, v, base_key))
            else:
                wanted.append((axis, v, _key({**base_topology, axis: v})))
    counts: dict[tuple, list[int]] = {}
    for axis, value, pkey in wanted:
        for r in recs:
            if _key(r["parameters"]) != pkey:
                continue
            agents = value if axis == "agents" else base_agents.get(r["scenario"])
            if r["agents"] != agents:
                continue
            refs = ["truth"] + (["paper"] if r["scenario"] in paper_differs else [])
            for ref in refs:
                ok = r["correct"] if ref == "truth" else r["correct_vs_paper"]
                c = counts.setdefault((axis, r["scenario"], _phase(r), ref, value), [0, 0])
                c[0] += bool(ok)
                c[1] += 1
        for sc in scen_order:  # keep empty cells visible
            for (s, ph) in order:
                if s == sc:
                    counts.setdefault((axis, sc, ph, "truth", value), [0, 0])
    axis_rank = {a: i for i, a in enumerate(["base", *sweeps])}
    value_rank = {(a, repr(v)): i for i, (a, v, _) in enumerate(wanted)}
    rows = []
    for (axis, sc, ph, ref, value), (k, n) in counts.items():
        lo, hi = wilson_interval(k, n)
        rows.append({"axis": axis, "scenario": sc, "phase": ph, "reference": ref, "value": value,
                     "k": k, "n": n, "p": (k / n) if n else None, "lo": lo, "hi": hi})
    rows.sort(key=lambda r: (axis_rank[r["axis"]], scen_order.index(r["scenario"]),
                             order[(r["scenario"], r["phase"])], r["reference"] != "truth",
                             value_rank[(r["axis"], repr(r["value"]))]))
    return rows


def outcomes(records: list[dict], base_agents: dict[str, int], base_topology: dict) -> list[dict]:
    """How often each Betti pair came out at the base setting, per scenario and phase."""
    base_key = _key(base_topology)
    out: dict[tuple[str, str], Counter] = defaultdict(Counter)
    truth: dict[tuple[str, str], list] = {}
    paper: dict[tuple[str, str], list | None] = {}
    for r in records:
        if _key(r["parameters"]) != base_key or r["agents"] != base_agents.get(r["scenario"]):
            continue
        key = (r["scenario"], _phase(r))
        out[key][tuple(r["betti"])] += 1
        truth[key] = r["truth"]
        paper[key] = r.get("paper_betti")
    return [{"scenario": s, "phase": ph, "truth": truth[(s, ph)], "paper_betti": paper[(s, ph)],
             "counts": [[list(b), c] for b, c in sorted(cnt.items(), key=lambda x: (-x[1], x[0]))]}
            for (s, ph), cnt in out.items()]


def find_minimum(rows: list[dict], axes=("agents", "n_events", "n_landmarks"), threshold: float = 0.95) -> list[dict]:
    """Smallest value of each axis that keeps P(correct) >= ``threshold``.

    For each (scenario, phase) and axis (judged against the truth), the
    minimum is the smallest tested value v such that P(correct) >= threshold
    at v and at every larger tested value ("keeps"); None if the largest
    value already fails.  ``first_pass`` is the smallest value with
    P(correct) >= threshold regardless of larger values.
    """
    out = []
    groups: dict[tuple, list[dict]] = defaultdict(list)
    for r in rows:
        if r["axis"] in axes and r["reference"] == "truth" and r["n"] > 0:
            groups[(r["scenario"], r["phase"], r["axis"])].append(r)
    for (sc, ph, axis), rs in groups.items():
        rs = sorted(rs, key=lambda r: r["value"])
        minimum = None
        for r in reversed(rs):
            if r["p"] >= threshold:
                minimum = r
            else:
                break
        first = next((r for r in rs if r["p"] >= threshold), None)
        out.append({"scenario": sc, "phase": ph, "axis": axis, "threshold": threshold,
                    "values": [r["value"] for r in rs], "p": [r["p"] for r in rs],
                    "minimum": None if minimum is None else minimum["value"],
                    "at_minimum": None if minimum is None else {k: minimum[k] for k in ("k", "n", "p", "lo", "hi")},
                    "first_pass": None if first is None else first["value"]})
    return out


def verdict_group(r: dict) -> str:
    """Row label of a record in :func:`verdict_table`: generated arenas by hole count, else scenario (phase)."""
    m = re.fullmatch(r"gen\d+-h(\d+|any)", r["scenario"])
    if m:
        return f"generated, {m.group(1)} holes"
    return r["scenario"] if r.get("phase") in (None, ALL_PHASES) else f"{r['scenario']} {r['phase']}"


#: The two groups of :func:`verdict_table` that split every record by its arena
#: (:func:`swarm_topo_ros.sim.explored.arena_unambiguous`).
UNAMBIGUOUS = f"all, unambiguous arenas (every hole >= {EXPLORED.unambiguous_factor:g} x resolution, or none)"
AMBIGUOUS = f"all, ambiguous arenas (a hole under {EXPLORED.unambiguous_factor:g} x resolution)"
SUBSETS = (UNAMBIGUOUS, AMBIGUOUS)


def verdict_table(records: list[dict], base_agents: dict[str, int], base_topology: dict) -> list[dict]:
    """How trustworthy the verdicts are, at the base setting, per group and over all.

    Per group (:func:`verdict_group`), ``all``, and ``all`` split into
    :data:`UNAMBIGUOUS` and :data:`AMBIGUOUS` arenas: n, confident, correct
    among the confident, correct, wrong, wrong that said undetermined, each
    proportion with its Wilson 95% interval.  Correct is against the explored
    truth (the record's ``correct``).
    """
    base_key = _key(base_topology)
    groups: dict[str, list[dict]] = defaultdict(list)
    for r in records:
        if r.get("verdict") is None or _key(r["parameters"]) != base_key \
                or r["agents"] != base_agents.get(r["scenario"]):
            continue
        groups[verdict_group(r)].append(r)
        groups["all"].append(r)
        if "unambiguous" in r:  # judged apart: where the truth settles every hole count, and where it does not
            groups[UNAMBIGUOUS if r["unambiguous"] else AMBIGUOUS].append(r)
    out = []
    for g, rs in sorted(groups.items(), key=lambda kv: (kv[0] in SUBSETS, kv[0] == "all", kv[0])):
        conf = [r for r in rs if r["verdict"] == "confident"]
        wrong = [r for r in rs if not r["correct"]]
        cells = {"n": (len(rs), len(rs)), "p_confident": (len(conf), len(rs)),
                 "p_correct_given_confident": (sum(r["correct"] for r in conf), len(conf)),
                 "p_correct": (len(rs) - len(wrong), len(rs)),
                 "p_undetermined_given_wrong": (sum(r["verdict"] != "confident" for r in wrong), len(wrong))}
        row = {"group": g, "n": len(rs)}
        for name, (k, n) in list(cells.items())[1:]:
            lo, hi = wilson_interval(k, n)
            row[name] = {"k": k, "n": n, "p": (k / n) if n else None, "lo": lo, "hi": hi}
        out.append(row)
    return out
