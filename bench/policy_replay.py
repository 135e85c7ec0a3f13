"""Replay this tree's adaptive policy and map rule over the periodic barcodes a map study stored.

    .venv/bin/python bench/map_study.py ... --out study.json      # stores every run's barcodes
    (change control/adaptive.py or control/map_description.py)
    .venv/bin/python bench/policy_replay.py study.json [--check]

A run is deterministic in sim time and its barcodes depend only on when the phases switched.  So a changed
policy or map rule, fed the stored barcodes one by one (``protocol/adaptive_loop.py``, as the controller is),
gives the run it would have made for as long as it switches where the stored run switched: exact up to its
first different decision, and to the end when that decision is to finish.  A run whose replay would switch
elsewhere is reported as diverged (run it).  Each replayed map is judged against the stored run's explored
truth (``map_matches(..., stated=True)``); a replay that finishes earlier may have covered less, which the
stored truth does not know.  ``--check`` asserts that an unchanged tree reproduces every stored map text.
Session 13 (docs/accuracy.md) replayed map-rule variants this way.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from swarm_topo_ros.control.adaptive import AdaptiveParams
from swarm_topo_ros.control.map_description import TopologicalMap, describe_map, map_matches
from swarm_topo_ros.defaults import ROS
from swarm_topo_ros.protocol.adaptive_loop import EXTEND, FINISH, SWITCH, AdaptiveLoop
from swarm_topo_ros.study.stats import wilson_interval

PERIOD = ROS.barcode_period  # s, the study's runs' (closed_loop.run_loop's default)


def stored_decisions(record: dict) -> list[str]:
    """EXTEND / SWITCH / FINISH of the stored run at each of its barcodes."""
    ends = [round(p[2], 6) for p in record["phases"]]
    return [(FINISH if round(b[0], 6) == ends[-1] else SWITCH) if round(b[0], 6) in ends else EXTEND
            for b in record["barcodes"]]


def replay(record: dict, params: AdaptiveParams | None = None) -> tuple[TopologicalMap | None, float]:
    """The map this tree makes from ``record``'s barcodes, and the sim time (s) its run ends; (None, t) when
    its decision at ``t`` differs from the stored run's and is not to finish."""
    params = params or AdaptiveParams(max_duration=record["max_duration"])
    loop = AdaptiveLoop(params, PERIOD)
    t = 0.0
    for b, kind in zip(record["barcodes"], stored_decisions(record)):
        t, motion, betti, verdict, threshold, w0 = b[:6]
        if loop.phase.motion != motion:
            raise ValueError(f"{record.get('arena')}: barcode at {t:g} s is {motion}, the replay is in "
                             f"{loop.phase.motion}")
        d = loop.decide(t, (int(betti[0]), int(betti[1])), 1, max(t - w0, 1e-9), verdict, threshold)
        if d.kind == FINISH:
            break
        if d.kind != kind:
            return None, t
    return describe_map(loop.policy.history), t


def _cell(k: int, n: int) -> str:
    lo, hi = wilson_interval(k, n) if n else (0.0, 1.0)
    return f"{k}/{n} [{lo:.2f}, {hi:.2f}]"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("study", type=Path)
    p.add_argument("--check", action="store_true", help="every replayed map must equal the stored one")
    a = p.parse_args(argv)
    records = [r for r in json.loads(a.study.read_text()) if "error" not in r and "barcodes" in r]
    sets: dict[str, list] = {}
    mismatches = 0
    for r in records:
        m, t = replay(r)
        name = "D3" if r["arena_seed"] < 0 else "generated"
        sets.setdefault(name, []).append((r, m, t))
        if a.check and (m is None or m.text != r["map"]["text"]):
            mismatches += 1
            print(f"differs: {r['arena']} seed {r['seed']}: {None if m is None else m.text}", file=sys.stderr)
    print("| set | runs | diverged | confident map | right at the stated resolution, given confident |")
    print("|---|---|---|---|---|")
    for name, rows in sorted(sets.items()):
        done = [(r, m) for r, m, _ in rows if m is not None]
        conf = [(r, m) for r, m in done if m.confident]
        right = sum(map_matches(m, r["truth"], stated=True) for r, m in conf)
        print(f"| {name} | {len(rows)} | {len(rows) - len(done)} | {_cell(len(conf), len(done))} | "
              f"{_cell(right, len(conf))} |")
    if a.check:
        print(f"{len(records) - mismatches} of {len(records)} stored maps reproduced", file=sys.stderr)
    return 1 if mismatches else 0


if __name__ == "__main__":
    sys.exit(main())
