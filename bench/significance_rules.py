"""Evaluate significance rules on features from bench/significance_features.py (not a test).

Every candidate is :func:`swarm_topo_ros.topology.significance.judge` (the
gap cut with a floor, per component) on a grid of (floor, gap, band), alone
(``single``) or confirmed on the disjoint window before (``confirmed``,
:func:`~swarm_topo_ros.topology.significance.confirm`, the shipped rule);
``recorded`` is the verdict the feature run itself gave (its settings);
``old`` re-applies the previous rule (0.25 of each component's range plus a
one-bar gap rule, no verdict: always "confident") to the recorded bars, which
gives the before-numbers on features collected at the old fixed 40 s window
(``--set window_agent_events=none``).  Correct = against the
explored-region truth (b0 equal, b1 between the resolved and all holes).

    .venv/bin/python bench/significance_rules.py /tmp/sig/gen_tune.jsonl --grid          # choose
    .venv/bin/python bench/significance_rules.py /tmp/sig/gen_held.jsonl                 # report

Prints, per group: n, P(confident), P(correct | confident), P(correct), and the
share of wrong answers that say undetermined, with Wilson 95% intervals.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from swarm_topo_ros.defaults import TOPOLOGY
from swarm_topo_ros.study.stats import wilson_interval
from swarm_topo_ros.topology.significance import CONFIDENT, ComponentBars, confirm, judge


def _sig(feat: dict, params, boundary: bool = False):
    comps = [ComponentBars(np.asarray(c["h1"]), np.asarray(c["h0"]), c["end"]) for c in feat["comps"]]
    return judge(comps, feat["n_kept"], sum(c["n_l"] for c in feat["comps"]), params, boundary=boundary)


def old_rule(rec: dict) -> tuple[int, int]:
    """The rule before this change (main ea53dc3), re-applied to the recorded bars for comparison.

    Per component: bars >= 0.25 of its filtration end count; if no H1 bar
    does, the longest counts when >= 1.6 x the second and >= 0.14 of the end.
    """
    b0 = b1 = 0
    for c in rec["comps"]:
        end = c["end"]
        h1 = sorted(c["h1"], reverse=True)
        k1 = sum(1 for x in h1 if x >= 0.25 * end and x > 0)
        if k1 == 0 and h1:
            second = h1[1] if len(h1) > 1 else 0.0
            if h1[0] >= 0.14 * end and h1[0] >= 1.6 * second and h1[0] > 0:
                k1 = 1
        b0 += 1 + sum(1 for x in c["h0"] if x >= 0.25 * end and x > 0)
        b1 += k1
    return b0, b1


def judged(rec: dict, rule: str, params) -> tuple[tuple[int, int], bool]:
    """(betti, confident) of one feature record: ``recorded`` (as the run judged it), ``single`` or ``confirmed``."""
    if rule == "recorded":
        return tuple(rec["betti"]), rec.get("verdict", CONFIDENT) == CONFIDENT
    if rule == "old":
        return old_rule(rec), True
    boundary = rec["motion"] in params.boundary_motions
    sig = _sig(rec, params, boundary)
    if rule == "confirmed":
        sig = confirm(sig, None if rec.get("prev") is None else _sig(rec["prev"], params, boundary))
    return sig.betti, sig.verdict == CONFIDENT


def correct(rec: dict, betti) -> bool:
    """Against the explored truth: b0 equal, b1 within its range (resolved .. all holes)."""
    lo, hi = rec.get("b1_range", [rec["explored"][1]] * 2)
    return int(betti[0]) == rec["explored"][0] and lo <= int(betti[1]) <= hi


def group_of(rec: dict) -> str:
    if rec["kind"] == "generated":
        return f"generated, {rec['holes']} holes"
    if rec["kind"] == "case":
        return f"case {rec['case']} t={rec['t']:.0f}"
    return f"Table II phase {rec['phase']}"


def score(recs: list[dict], rule: str, params) -> dict:
    n = conf = conf_ok = ok = wrong = wrong_und = 0
    for r in recs:
        betti, confident = judged(r, rule, params)
        right = correct(r, betti)
        n += 1
        ok += right
        conf += confident
        conf_ok += confident and right
        wrong += not right
        wrong_und += (not right) and (not confident)
    return {"n": n, "conf": conf, "conf_ok": conf_ok, "ok": ok, "wrong": wrong, "wrong_und": wrong_und}


def fmt(k: int, n: int) -> str:
    if n == 0:
        return "-"
    lo, hi = wilson_interval(k, n)
    return f"{k}/{n} = {k / n:.2f} [{lo:.2f}, {hi:.2f}]"


def table(recs: list[dict], rule: str, params, by_time: bool = False) -> str:
    """One row per group; ``by_time``: generated groups split by the estimate's sim time too."""
    groups = defaultdict(list)
    for r in recs:
        suffix = f", t={r['t']:.0f}" if by_time and r["kind"] == "generated" else ""
        groups[group_of(r) + suffix].append(r)
        if r["kind"] == "generated":
            groups["generated, all" + suffix].append(r)
    groups["all"] = recs
    lines = ["| group | P(confident) | P(correct given confident) | P(correct) | wrong that say undetermined |",
             "|---|---|---|---|---|"]
    for g in sorted(groups, key=lambda x: (x == "all", x)):
        s = score(groups[g], rule, params)
        lines.append(f"| {g} | {fmt(s['conf'], s['n'])} | {fmt(s['conf_ok'], s['conf'])} | {fmt(s['ok'], s['n'])} | "
                     f"{fmt(s['wrong_und'], s['wrong'])} |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("files", nargs="+", type=Path)
    ap.add_argument("--rule", default="confirmed", choices=["confirmed", "single", "recorded", "old"])
    ap.add_argument("--floor", type=float, default=TOPOLOGY.min_persistence_fraction)
    ap.add_argument("--gap", type=float, default=TOPOLOGY.feature_gap)
    ap.add_argument("--band", type=float, default=TOPOLOGY.ambiguity_band)
    ap.add_argument("--kind", default=None, help="only records of this kind (generated, case, table2)")
    ap.add_argument("--grid", action="store_true", help="grid of floor x gap x band, both rules")
    ap.add_argument("--target", type=float, default=0.98, help="P(correct | confident) wanted (grid)")
    ap.add_argument("--by-time", action="store_true", help="split the generated groups by the estimate's time")
    a = ap.parse_args()
    recs = [json.loads(line) for f in a.files for line in f.open()]
    if a.kind:
        recs = [r for r in recs if r["kind"] == a.kind]
    if a.grid:
        rows = []
        for rule in ("single", "confirmed"):
            for floor in (0.08, 0.10, 0.12, 0.14, 0.16):
                for gap in (1.3, 1.5, 1.7, 2.0, 2.3):
                    for band in (1.0001, 1.1, 1.2, 1.3):
                        p = dataclasses.replace(TOPOLOGY, min_persistence_fraction=floor, feature_gap=gap,
                                                ambiguity_band=band)
                        rows.append((rule, floor, gap, band, score(recs, rule, p)))
        print("| rule | floor | gap | band | P(confident) | P(correct given confident) | P(correct) | "
              "wrong that say undetermined |")
        print("|---|---|---|---|---|---|---|---|")
        best_ok = sorted(rows, key=lambda r: -r[4]["ok"])[:5]
        good = [r for r in rows if r[4]["conf"] and r[4]["conf_ok"] / r[4]["conf"] >= a.target]
        best_conf = sorted(good, key=lambda r: -r[4]["conf"])[:8]
        for rule, floor, gap, band, s in best_ok + best_conf:
            print(f"| {rule} | {floor} | {gap} | {band:g} | {fmt(s['conf'], s['n'])} | {fmt(s['conf_ok'], s['conf'])} | "
                  f"{fmt(s['ok'], s['n'])} | {fmt(s['wrong_und'], s['wrong'])} |")
        return
    p = dataclasses.replace(TOPOLOGY, min_persistence_fraction=a.floor, feature_gap=a.gap, ambiguity_band=a.band)
    print(f"rule {a.rule}, floor {a.floor}, gap {a.gap}, band {a.band}: {len(recs)} estimates")
    print(table(recs, a.rule, p, by_time=a.by_time))


if __name__ == "__main__":
    main()
