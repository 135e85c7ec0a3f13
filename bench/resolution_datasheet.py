"""The resolution datasheet (docs/resolution.md): P(one round hole is seen) against its diameter and density.

    .venv/bin/python bench/resolution_datasheet.py --seeds 0-39 --out out/resolution_tuning
    .venv/bin/python bench/resolution_datasheet.py --seeds 1000-1039 --out out/resolution_heldout

Each trial: a square room (``--side`` mm) with one centred disc hole of each
``--diameters`` (0 = none, the false-alarm control), ``--densities`` x the
paper's agent density, RW from a uniform start, the shipped estimate at
``--t-end`` s (:mod:`swarm_topo_ros.study.resolution`).  Writes
``OUT/records.json``, ``OUT/sheet.json`` and ``OUT/sheet.md`` and prints the
diameter the rule (:func:`~swarm_topo_ros.study.resolution.resolved_diameter`)
gives.  At most 2 worker processes (the machine has 2 shared cores).
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from multiprocessing import Pool
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from swarm_topo_ros.study.resolution import Trial, resolved_diameter, run_trial, sheet


def _seeds(text: str) -> list[int]:
    lo, _, hi = text.partition("-")
    return list(range(int(lo), int(hi or lo) + 1))


def _floats(text: str) -> list[float]:
    return [float(x) for x in text.split(",") if x]


def _cell(c: dict) -> str:
    return f"{c['k']}/{c['n']} = {c['p']:.2f} [{c['lo']:.2f}, {c['hi']:.2f}]"


def markdown(rows: list[dict], seeds: list[int]) -> str:
    lines = [f"Seeds {seeds[0]}-{seeds[-1]} ({len(seeds)} per cell); cells `k/n = p [Wilson 95 %]`.", "",
             "| density x paper | agents | hole diameter, mm | P(seen: b0 = 1, b1 >= 1) | P(detected: (1, 1)) | "
             "P(detected and confident) |",
             "|---|---|---|---|---|---|"]
    for r in rows:
        if r["d"] > 0:
            lines.append(f"| {r['density_factor']:g} | {r['agents']} | {r['d']:g} | {_cell(r['seen'])} | "
                         f"{_cell(r['detected'])} | {_cell(r['detected_confident'])} |")
        else:
            lines.append(f"| {r['density_factor']:g} | {r['agents']} | none | false alarm (b1 >= 1): "
                         f"{_cell(r['false_alarm'])} | - | confident false alarm: "
                         f"{_cell(r['false_alarm_confident'])} |")
    return "\n".join(lines) + "\n"


def report(rows: list[dict], seeds: list[int], densities: list[float]) -> str:
    """The sheet's markdown and the diameter the rule gives at each density."""
    lines = [markdown(rows, seeds)]
    for f in densities:
        lines.append(f"density x{f:g}: resolved diameter (Wilson lower bound >= 0.85 from it on): P(seen) "
                     f"{resolved_diameter(rows, f)} mm, P(detected) {resolved_diameter(rows, f, key='detected')} mm")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=_seeds, default=_seeds("0-39"), help="e.g. 0-39 (tuning), 1000-1039 (held out)")
    ap.add_argument("--diameters", type=_floats, default=_floats("0,100,125,150,175,200,250,300,400"),
                    help="mm, comma list (0 = no hole)")
    ap.add_argument("--densities", type=_floats, default=_floats("0.5,1,2"), help="x the paper's density")
    ap.add_argument("--t-end", type=float, default=60.0, help="s of RW from a uniform start")
    ap.add_argument("--side", type=float, default=800.0, help="room side, mm")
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
    else:
        trials = [Trial(d, f, s, a.t_end, a.side) for f in a.densities for d in a.diameters for s in a.seeds]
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
    print(report(rows, a.seeds, a.densities))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
