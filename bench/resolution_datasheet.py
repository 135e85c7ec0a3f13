"""The resolution datasheet (docs/resolution.md): P(one round hole is seen) against its diameter and density.

    .venv/bin/python bench/resolution_datasheet.py --seeds 0-39 --out out/resolution_tuning
    .venv/bin/python bench/resolution_datasheet.py --seeds 1000-1039 --out out/resolution_heldout
    .venv/bin/python bench/resolution_datasheet.py --seeds 2000-2019 --densities 1 \
        --sides 800,1200,1600,2000 --diameters 0,250,300,400,500 --out out/resolution_sizes

Each trial: a square room (each of ``--sides`` mm) with one centred disc hole of each
``--diameters`` (0 = none, the false-alarm control), ``--densities`` x the
paper's agent density, RW from a uniform start, the shipped estimate at
``--t-end`` s (:mod:`swarm_topo_ros.study.resolution`).  Writes
``OUT/records.json``, ``OUT/sheet.json`` and ``OUT/sheet.md`` and prints the
diameter the rule (:func:`~swarm_topo_ros.study.resolution.resolved_diameter`)
gives, the reference threshold of the stated-resolution rule
(:func:`~swarm_topo_ros.study.resolution.reference_threshold`) and how that
rule splits the trials (:func:`~swarm_topo_ros.study.resolution.stated_check`).
At most 2 worker processes (the machine has 2 shared cores).
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from multiprocessing import Pool
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from swarm_topo_ros.defaults import EXPLORED
from swarm_topo_ros.study.resolution import (
    Trial,
    reference_threshold,
    resolved_diameter,
    run_trial,
    sheet,
    stated_check,
)


def _seeds(text: str) -> list[int]:
    lo, _, hi = text.partition("-")
    return list(range(int(lo), int(hi or lo) + 1))


def _floats(text: str) -> list[float]:
    return [float(x) for x in text.split(",") if x]


def _cell(c: dict) -> str:
    return f"{c['k']}/{c['n']} = {c['p']:.2f} [{c['lo']:.2f}, {c['hi']:.2f}]"


def markdown(rows: list[dict], seeds: list[int]) -> str:
    lines = [f"Seeds {seeds[0]}-{seeds[-1]} ({len(seeds)} per cell); cells `k/n = p [Wilson 95 %]`.", "",
             "| room side, mm | density x paper | agents | hole diameter, mm | P(seen: b0 = 1, b1 >= 1) | "
             "P(detected: (1, 1)) | P(detected and confident) | P(confident miss: b1 = 0) "
             "| threshold, s: median | stated resolution, mm: median [min, max] |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        thr = "-" if r.get("threshold_median") is None else f"{r['threshold_median']:.2f}"
        res = ("-" if r.get("resolution_median") is None else
               f"{r['resolution_median']:.0f} [{r['resolution_range'][0]:.0f}, {r['resolution_range'][1]:.0f}]")
        head = f"| {r.get('side', Trial.side):g} | {r['density_factor']:g} | {r['agents']} "
        if r["d"] > 0:
            lines.append(f"{head}| {r['d']:g} | {_cell(r['seen'])} | {_cell(r['detected'])} | "
                         f"{_cell(r['detected_confident'])} | {_cell(r['confident_miss'])} | {thr} | {res} |")
        else:
            lines.append(f"{head}| none | false alarm (b1 >= 1): {_cell(r['false_alarm'])} | - | "
                         f"confident false alarm: {_cell(r['false_alarm_confident'])} | - | {thr} | {res} |")
    return "\n".join(lines) + "\n"


def report(rows: list[dict], records: list[dict], seeds: list[int], densities: list[float],
           sides: list[float]) -> str:
    """The sheet's markdown, the diameter the rule gives at each side and density, the reference threshold
    and the stated-resolution check."""
    lines = [markdown(rows, seeds)]
    for side in sides:
        for f in densities:
            lines.append(f"side {side:g} mm, density x{f:g}: resolved diameter (Wilson lower bound >= 0.85 from it "
                         f"on): P(seen) {resolved_diameter(rows, f, side=side)} mm, "
                         f"P(detected) {resolved_diameter(rows, f, key='detected', side=side)} mm")
    if all("threshold" in r for r in records):
        try:
            ref = reference_threshold(records, EXPLORED.resolved_hole_diameter)
            lines.append(f"reference threshold (95th percentile, {Trial.side:g} mm room, x1, holes >= "
                         f"{EXPLORED.resolved_hole_diameter:g} mm): {ref:.3f} s")
        except ValueError as exc:
            lines.append(f"reference threshold: {exc}")
    if all("resolution_mm" in r for r in records):
        names = {"at_or_above": "hole >= the estimate's stated resolution",
                 "below": "hole < the estimate's stated resolution",
                 "product": f"hole >= {EXPLORED.resolved_hole_diameter:g} mm (the product's resolution)"}
        for k, c in stated_check(records).items():
            lines.append(f"{names[k]}: {c['n']} trials; P(seen) {_cell(c['seen'])}; P(confident) "
                         f"{_cell(c['confident'])}; P((1, 1) given confident) {_cell(c['right_given_confident'])}")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=_seeds, default=_seeds("0-39"), help="e.g. 0-39 (tuning), 1000-1039 (held out)")
    ap.add_argument("--diameters", type=_floats, default=_floats("0,100,125,150,175,200,250,300,400"),
                    help="mm, comma list (0 = no hole)")
    ap.add_argument("--densities", type=_floats, default=_floats("0.5,1,2"), help="x the paper's density")
    ap.add_argument("--t-end", type=float, default=60.0, help="s of RW from a uniform start")
    ap.add_argument("--sides", type=_floats, default=[Trial.side], help="room sides, mm, comma list")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--resheet", action="store_true", help="re-make the sheet from OUT/records.json (no runs)")
    a = ap.parse_args(argv)
    if a.resheet:
        records = json.loads((a.out / "records.json").read_text())
        for r in records:  # records of before the 'seen' column
            if r["d"] > 0 and "seen" not in r:
                r["seen"] = r["betti"][0] == 1 and r["betti"][1] >= 1
        a.seeds, a.densities = sorted({r["seed"] for r in records}), sorted({r["density_factor"] for r in records})
        a.sides = sorted({r.get("side", Trial.side) for r in records})
    else:
        trials = [Trial(d, f, s, a.t_end, side) for side in a.sides for f in a.densities for d in a.diameters
                  for s in a.seeds]
        tic = time.perf_counter()
        if a.workers > 1:
            with Pool(a.workers) as pool:
                records = pool.map(run_trial, trials, chunksize=4)
        else:
            records = [run_trial(t) for t in trials]
        print(f"{len(trials)} trials in {time.perf_counter() - tic:.0f} s -> {a.out}")
    rows = sheet(records)
    a.out.mkdir(parents=True, exist_ok=True)
    (a.out / "records.json").write_text(json.dumps(records, indent=1))
    (a.out / "sheet.json").write_text(json.dumps(rows, indent=1))
    (a.out / "sheet.md").write_text(markdown(rows, a.seeds))
    print(report(rows, records, a.seeds, a.densities, a.sides))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
