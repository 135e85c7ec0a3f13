"""Replay an older map rule on the phases of a map study's runs, where that is exact (the 'before' of a change).

    git worktree add /tmp/old_tree <old commit>
    .venv/bin/python bench/map_replay.py --old-tree /tmp/old_tree --after after.json --out before.json \
        [--check before_runs.json]

The adaptive controller uses the map at two points only: the stop at a WF phase end (map consistent and
confident) and, inside a WF phase after a RW, whether ending it with (b0, b1) would leave the map
inconsistent (``AdaptiveParams.wait_to_confirm``).  The rest depends on the barcodes, which are the same for
the same phase switches (a run is deterministic in sim time).  So the old rule's run is the new run's
history up to the old rule's stop, provided that the old rule stops within that history (or both reach the
time limit) and that at every WF phase after a RW up to there, old and new agree on the inconsistency of
every hypothetical ending (b0, b1), 0 <= b0, b1 <= 8.  Trials where that fails are written to
``OUT.todo.json``: run them with the old code.  ``--check`` compares the replays with real runs of the old
code (phases, map text, verdict, correctness).  Session 12: 27 of 27 identical (docs/accuracy.md).
"""
from __future__ import annotations

import argparse
import importlib.util
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from swarm_topo_ros.control import map_description as new
from swarm_topo_ros.control.phase_record import PhaseRecord, betti_pair, splits_free_space

HYPOTHETICAL = [(a, b) for a in range(9) for b in range(9)]


def load_rule(tree: Path):
    """The ``map_description`` module of another checkout (its other imports are this tree's)."""
    spec = importlib.util.spec_from_file_location("old_map_description", tree / "swarm_topo_ros/control/map_description.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # dataclasses look their module up
    spec.loader.exec_module(mod)
    return mod


def _tallies(record: dict) -> list[tuple[int, int]]:
    """Each phase's periodic barcodes and those that split the free space (``PhaseRecord.n_periodic`` /
    ``n_split``): the record's own (fields 7-8, from session 18) or counted from its periodic barcodes (a
    barcode at a phase's end time belongs to that phase, as in ``protocol/adaptive_loop.py``)."""
    ends = [p[2] for p in record["phases"]]
    out = []
    for k, p in enumerate(record["phases"]):
        if len(p) > 7:
            out.append((int(p[6]), int(p[7])))
            continue
        lo = ends[k - 1] if k else -1.0
        mine = [b for b in record.get("barcodes", []) if lo + 1e-6 < b[0] <= p[2] + 1e-6]
        out.append((len(mine), sum(splits_free_space(b[2]) for b in mine)))
    return out


def phases_of(record: dict) -> list[PhaseRecord]:
    # records before session 16 have no confirming window's Betti numbers (6th field)
    return [PhaseRecord(motion=p[0], betti=tuple(p[1]), t_end=p[2], verdict=p[3], threshold=p[4],
                        previous_betti=betti_pair(p[5] if len(p) > 5 else None), n_periodic=n, n_split=k)
            for p, (n, k) in zip(record["phases"], _tallies(record))]


def _stops(md, h: list[PhaseRecord], max_t: float) -> bool:
    m = md.describe_map(h)
    had_rw = any(p.motion == "RW" for p in h)
    return (h[-1].motion == "WF" and had_rw and bool(m.consistent) and m.confident is not False) \
        or h[-1].t_end >= max_t - 1e-6


def _contradicts(md, h: list[PhaseRecord], betti: tuple[int, int]) -> bool:
    if not any(p.motion == "RW" for p in h):
        return False
    return not md.describe_map(h + [PhaseRecord(motion="WF", betti=betti)]).consistent


def replay(old, record: dict) -> tuple[dict | None, str]:
    """(the old rule's record, "") or (None, why it cannot be replayed)."""
    h = phases_of(record)
    max_t = float(record.get("max_duration", 900.0))
    for k in range(len(h)):
        if h[k].motion == "WF":
            for b in HYPOTHETICAL:
                if _contradicts(old, h[:k], b) != _contradicts(new, h[:k], b):
                    return None, f"WF phase {k}: old and new differ on ending with {b}"
        if _stops(old, h[:k + 1], max_t):
            m, cut, truth = old.describe_map(h[:k + 1]), h[:k + 1], record["truth"]
            conf_t = next((cut[j].t_end for j in range(len(cut)) if old.describe_map(cut[:j + 1]).confident), None)
            return dict(record, phases=record["phases"][:k + 1], map=m.to_dict(), confident=bool(m.confident),
                        correct=old.map_matches(m, truth), correct_stated=old.map_matches(m, truth, stated=True),
                        wrong_claims=[c for c, ok in old.judge_map(m, truth).items() if not ok],
                        t_confident=conf_t, sim_time=cut[-1].t_end, wall_time=None, replayed=True), ""
    return None, "the old rule goes on past the new run's end"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--old-tree", type=Path, required=True)
    p.add_argument("--after", type=Path, required=True, help="the map study's records under the new rule")
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--check", type=Path, help="records of real runs of the old code, to compare")
    a = p.parse_args(argv)
    old = load_rule(a.old_tree)
    out, todo = [], []
    for r in (r for r in json.loads(a.after.read_text()) if "error" not in r):
        rec, why = replay(old, r)
        if rec is None:
            todo.append({"task_id": r["task_id"], "arena_seed": r["arena_seed"], "seed": r["seed"], "why": why})
        else:
            out.append(rec)
    a.out.write_text(json.dumps(out, indent=1) + "\n")
    Path(f"{a.out}.todo.json").write_text(json.dumps(todo, indent=1) + "\n")
    print(f"{len(out)} replayed, {len(todo)} to run with the old code ({a.out}.todo.json)")
    if a.check:
        real = {(r["arena_seed"], r["seed"]): r for r in json.loads(a.check.read_text()) if "error" not in r}
        pairs = [(rec, real[(rec["arena_seed"], rec["seed"])]) for rec in out if (rec["arena_seed"], rec["seed"]) in real]
        bad = [rec for rec, x in pairs if (x["phases"], x["map"]["text"], x["confident"], x["correct"])
               != (rec["phases"], rec["map"]["text"], rec["confident"], rec["correct"])]
        for rec in bad:
            print("differs:", rec["arena_seed"], rec["seed"])
        print(f"checked {len(pairs)} against real runs: {len(pairs) - len(bad)} identical")
    return 0


if __name__ == "__main__":
    sys.exit(main())
