"""tables.md and PNG plots of an accuracy study (matplotlib imported lazily)."""
from __future__ import annotations

from collections import defaultdict
from pathlib import Path

from .stats import ALL_PHASES, NO_PHASE

AXIS_TITLES = {
    "base": "base setting",
    "agents": "number of agents",
    "n_events": "n_E (witness events)",
    "n_landmarks": "n_l (landmarks)",
    "nu": "nu (lazy witness)",
    "window": "time window, s",
}


def fmt_value(axis: str, v) -> str:
    if axis == "window" and v is None:
        return "all"
    if isinstance(v, float) and v.is_integer():
        return f"{v:g}"
    return str(v)


def fmt_cell(r: dict) -> str:
    if not r["n"]:
        return "–"
    return f"{r['p']:.2f} ({r['k']}/{r['n']}) [{r['lo']:.2f}, {r['hi']:.2f}]"


def row_label(r: dict) -> str:
    ph = "" if r["phase"] == NO_PHASE else f" {r['phase']}"
    ref = " (vs paper)" if r["reference"] == "paper" else ""
    return f"{r['scenario']}{ph}{ref}"


def _betti(b) -> str:
    if b is None:
        return "–"
    if b and isinstance(b[0], list):
        return " ".join(_betti(x) for x in b)
    return f"({b[0]}, {b[1]})"


def base_table(rows: list[dict], outcome_rows: list[dict], phase_info: dict) -> list[str]:
    """Markdown lines: P(correct) at the base setting with truth, paper and outcome counts."""
    outc = {(o["scenario"], o["phase"]): o for o in outcome_rows}
    lines = ["| scenario | phase | motion | truth | accepted | paper | P(correct) | 95% CI | n | "
             "outcomes (betti: runs) |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["axis"] != "base":
            continue
        info = phase_info.get((r["scenario"], r["phase"]), {})
        o = outc.get((r["scenario"], r["phase"]))
        oc = "; ".join(f"{_betti(b)}: {c}" for b, c in o["counts"]) if o else ""
        ref = r["reference"]
        p = "–" if r["p"] is None else f"{r['p']:.2f}"
        lines.append(f"| {r['scenario']}{' (vs paper)' if ref == 'paper' else ''} | {r['phase']} | "
                     f"{info.get('motion', '')} | {_betti(info.get('truth'))} | {info.get('accepted', '')} | "
                     f"{_betti(info.get('paper'))} | "
                     f"{p} ({r['k']}/{r['n']}) | [{r['lo']:.2f}, {r['hi']:.2f}] | {r['n']} | "
                     f"{oc if ref == 'truth' else ''} |")
    return lines


def axis_table(rows: list[dict], axis: str) -> list[str]:
    """Markdown lines: one row per scenario/phase/reference, one column per value of ``axis``."""
    rs = [r for r in rows if r["axis"] == axis]
    values = list(dict.fromkeys(repr(r["value"]) for r in rs))
    vals = {repr(r["value"]): r["value"] for r in rs}
    by_row: dict[str, dict[str, dict]] = defaultdict(dict)
    for r in rs:
        by_row[row_label(r)][repr(r["value"])] = r
    head = "| scenario | " + " | ".join(f"{axis} = {fmt_value(axis, vals[v])}" for v in values) + " |"
    lines = [head, "|---|" + "---|" * len(values)]
    for label, cells in by_row.items():
        lines.append(f"| {label} | " + " | ".join(fmt_cell(cells[v]) if v in cells else "–" for v in values) + " |")
    return lines


def minimum_table(minima: list[dict]) -> list[str]:
    lines = ["| scenario | phase | axis | tested: P(correct) | smallest value keeping P >= 0.95 | P there [95% CI] |",
             "|---|---|---|---|---|---|"]
    for m in minima:
        tested = ", ".join(f"{fmt_value(m['axis'], v)}: {p:.2f}" for v, p in zip(m["values"], m["p"]))
        at = m["at_minimum"]
        mv = "none of the tested values" if m["minimum"] is None else fmt_value(m["axis"], m["minimum"])
        ci = "–" if at is None else f"{at['p']:.2f} ({at['k']}/{at['n']}) [{at['lo']:.2f}, {at['hi']:.2f}]"
        lines.append(f"| {m['scenario']} | {m['phase']} | {m['axis']} | {tested} | {mv} | {ci} |")
    return lines


def runtime_table(tasks: list[dict]) -> list[str]:
    """Markdown lines: mean simulation and estimate time per scenario and number of agents."""
    agg: dict[tuple, list] = defaultdict(lambda: [0, 0.0, 0, 0.0])
    for t in tasks:
        a = agg[(t["scenario"], t["agents"])]
        a[0] += 1
        a[1] += t["simulate_s"]
        a[2] += t["n_estimates"]
        a[3] += t["estimate_s"]
    lines = ["| scenario | agents | simulations | mean simulate s | estimates | mean estimate s |",
             "|---|---|---|---|---|---|"]
    scen = list(dict.fromkeys(sc for sc, _ in agg))
    for (sc, ag), (ns, ts, ne, te) in sorted(agg.items(), key=lambda x: (scen.index(x[0][0]), x[0][1])):
        lines.append(f"| {sc} | {ag} | {ns} | {ts / ns:.2f} | {ne} | {te / max(ne, 1):.3f} |")
    return lines


def accepted(r: dict) -> str:
    """What a record counted as correct: ``(b0, b1)``, or ``(b0, lo..hi)`` when holes under the
    resolution may or may not be seen (``explored_b1_range``)."""
    b0 = r.get("explored_truth", r["truth"])[0]
    lo, hi = r.get("explored_b1_range") or (r["truth"][1], r["truth"][1])
    return f"({b0}, {lo})" if lo == hi else f"({b0}, {lo}..{hi})"


def phase_info(records: list[dict]) -> dict:
    """Per (scenario, phase): motion, whole-arena truth, paper's Betti numbers, and ``accepted``: the
    distinct answers the records counted as correct (``; ``-joined, with ``ambiguous`` for an arena with a
    hole under ``EXPLORED.unambiguous_factor`` x the resolution)."""
    info: dict[tuple[str, str], dict] = {}
    seen: dict[tuple[str, str], dict[str, None]] = defaultdict(dict)
    for r in records:
        ph = NO_PHASE if r.get("phase") is None else r["phase"]
        info.setdefault((r["scenario"], ph), {"motion": r["motion"], "truth": r["truth"],
                                              "paper": r.get("paper_betti")})
        seen[(r["scenario"], ph)][accepted(r)] = None
        if r.get("unambiguous") is False:
            info[(r["scenario"], ph)]["ambiguous"] = True
    for key, answers in seen.items():
        info[key]["accepted"] = "; ".join(answers) + (" (ambiguous)" if info[key].get("ambiguous") else "")
    multi = defaultdict(list)
    for (sc, ph), i in sorted(info.items(), key=lambda x: x[0]):
        if ph != NO_PHASE:
            multi[sc].append(i)
    for sc in multi:
        info[(sc, ALL_PHASES)] = {"motion": "", "truth": None, "paper": None, "accepted": ""}
    return info


def _pcell(c: dict) -> str:
    if not c["n"]:
        return "–"
    return f"{c['k']}/{c['n']} = {c['p']:.2f} [{c['lo']:.2f}, {c['hi']:.2f}]"


def verdict_lines(verdicts: list[dict]) -> list[str]:
    """Markdown lines: P(confident), P(correct | confident), P(correct), P(undetermined | wrong) per group."""
    lines = ["| group | P(confident) | P(correct given confident) | P(correct) | wrong that say undetermined |",
             "|---|---|---|---|---|"]
    for v in verdicts:
        lines.append(f"| {v['group']} | {_pcell(v['p_confident'])} | {_pcell(v['p_correct_given_confident'])} | "
                     f"{_pcell(v['p_correct'])} | {_pcell(v['p_undetermined_given_wrong'])} |")
    return lines


def render_tables(study: dict) -> str:
    """The whole tables.md text of a study dict (as written to results.json)."""
    rows, cfg = study["tables"], study["config"]
    out = ["# Accuracy study", ""]
    base = cfg["base"]
    out.append(f"Seeds: {len(cfg['seeds'])} ({cfg['seeds'][0]}..{cfg['seeds'][-1]}); base setting: agents "
               + ", ".join(f"{k} {v}" for k, v in base["agents"].items()) + "; "
               + ", ".join(f"{k} = {v}" for k, v in base["topology"].items()) + ".")
    dirty = cfg.get("dirty") or []
    dirty_note = f" plus uncommitted changes ({'; '.join(dirty)})" if dirty else ""
    out.append(f"Commit {cfg.get('commit') or 'unknown'}{dirty_note}; "
               f"{cfg.get('executor', '')}; wall time {study.get('wall_time_s', 0):.0f} s.")
    out.append("")
    out.append("P(correct) = fraction of estimates whose (beta_0, beta_1) match what the swarm explored in the "
               "estimate's window (explored-region truth: beta_0 equal, beta_1 between the holes of at least the "
               "resolved size and all holes; walked wall rings for WF); cells are `P (k/n) [Wilson 95% CI]`.")
    if study.get("verdicts"):
        out += ["", "## Verdicts at the base setting", ""]
        out += verdict_lines(study["verdicts"])
    out += ["", "## P(correct) at the base setting", ""]
    out += base_table(rows, study.get("outcomes", []), phase_info(study["runs"]))
    for axis in cfg["sweeps"]:
        out += ["", f"## P(correct) vs {AXIS_TITLES.get(axis, axis)}", ""]
        out += axis_table(rows, axis)
    if study.get("minimum"):
        out += ["", "## Smallest value keeping P(correct) >= 0.95 (others at the base setting)", ""]
        out += minimum_table(study["minimum"])
    out += ["", "## Runtime", ""]
    out += runtime_table(study["tasks"])
    return "\n".join(out) + "\n"


def plot_axis(rows: list[dict], axis: str, path: Path, title: str | None = None) -> Path:
    """P(correct) vs ``axis`` with Wilson 95% error bars, one line per scenario/phase (vs truth)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rs = [r for r in rows if r["axis"] == axis and r["reference"] == "truth" and r["n"]]
    lines: dict[str, list[dict]] = defaultdict(list)
    for r in rs:
        lines[row_label(r)].append(r)
    values = list(dict.fromkeys(repr(r["value"]) for r in rs))
    vals = {repr(r["value"]): r["value"] for r in rs}
    numeric = all(isinstance(r["value"], (int, float)) and not isinstance(r["value"], bool) for r in rs)
    pos = {v: i for i, v in enumerate(values)}
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    n_lines = max(len(lines), 1)
    for j, (label, lr) in enumerate(lines.items()):
        lr = sorted(lr, key=lambda r: r["value"] if numeric else pos[repr(r["value"])])
        if numeric:  # dodge overlapping lines by 1% of the range
            span = (max(float(v["value"]) for v in rs) - min(float(v["value"]) for v in rs)) or 1.0
            x = [float(r["value"]) + 0.01 * span * (j - (n_lines - 1) / 2) for r in lr]
        else:
            x = [pos[repr(r["value"])] + 0.06 * (j - (n_lines - 1) / 2) for r in lr]
        y = [r["p"] for r in lr]
        err = [[max(0.0, r["p"] - r["lo"]) for r in lr], [max(0.0, r["hi"] - r["p"]) for r in lr]]
        ax.errorbar(x, y, yerr=err, marker="o", capsize=3, label=label)
    if not numeric:
        ax.set_xticks(range(len(values)))
        ax.set_xticklabels([fmt_value(axis, vals[v]) for v in values])
    ax.axhline(0.95, color="0.6", lw=0.8, ls="--")
    ax.set_ylim(-0.03, 1.03)
    ax.set_xlabel(AXIS_TITLES.get(axis, axis))
    ax.set_ylabel("P(correct Betti numbers)")
    n = max((r["n"] for r in rs), default=0)
    ax.set_title(title or f"P(correct) vs {AXIS_TITLES.get(axis, axis)} (n = {n} seeds, Wilson 95%)")
    ax.legend(fontsize=8, loc="best")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
