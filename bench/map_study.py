"""The map-level study (issue 20): adaptive runs from a clustered start, the final map judged claim by claim.

    .venv/bin/python bench/map_study.py --first-arena 1000 --arenas 100 --seeds 0 --d3-seeds 200-239 \
        --workers 2 --out /tmp/map_heldout.json

``--subsamples K [--subsample-quorum Q]`` estimates each window on K witness subsamples voted
(``TopologyParams.subsamples``), ``--no-confirm-boundary-growth`` stops a growing wall trace from
confirming (``TopologyParams.confirm_boundary_growth``, on by default since session 16),
``--confirm-merged-components`` lets an interior window with the same loops and more components confirm
(``TopologyParams.confirm_merged_components``), ``--components-from-agent-groups`` takes one component
when the agents form one group (``TopologyParams.components_from_agent_groups``); docs/accuracy.md
"Session 15" to "Session 17".  ``--sequence NM,WF,RW,RW,WF`` runs another motion sequence
(``AdaptiveParams.sequence``), ``--max-floor S`` caps the interior estimates' feature floor at S s
(``TopologyParams.max_floor``); docs/accuracy.md "Session 26".  ``--window-min S`` sets the shortest
window the event-stream rule may choose (``TopologyParams.window_min``); "Session 27".

Generated arenas from seed 1000 up (``ArenaGeneratorParams.heldout_first_seed``)
are held out; tune below it.  D3 runs use Table II's 250 agents.  Prints the
table of :func:`swarm_topo_ros.study.map_study.map_table` (markdown) and
writes every run's record to ``--out``.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from multiprocessing import Pool
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from swarm_topo_ros.control.adaptive import AdaptiveParams
from swarm_topo_ros.defaults import MOTION_TAU_EXIT, TOPOLOGY
from swarm_topo_ros.study.map_study import (
    MAX_DURATION,
    MIN_HOLE,
    d3_trials,
    map_markdown,
    map_table,
    map_trials,
    run_map_trial,
)
from swarm_topo_ros.topology.estimate_plan import walk_metric_motions_from
from swarm_topo_ros.topology.significance import quorum


def _seeds(text: str) -> list[int]:
    if not text:
        return []
    lo, _, hi = text.partition("-")
    return list(range(int(lo), int(hi) + 1)) if hi else [int(x) for x in text.split(",")]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--first-arena", type=int, default=1000)
    p.add_argument("--arenas", type=int, default=0)
    p.add_argument("--seeds", type=_seeds, default=[0], help="motion seeds per generated arena: A-B or a,b,c")
    p.add_argument("--d3-seeds", type=_seeds, default=[], help="D3 seeds: A-B or a,b,c")
    p.add_argument("--min-hole", type=float, default=MIN_HOLE)
    p.add_argument("--max-duration", type=float, default=MAX_DURATION)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--subsamples", type=int, default=TOPOLOGY.subsamples, help="witness subsamples per window")
    p.add_argument("--subsample-quorum", type=int, default=TOPOLOGY.subsample_quorum,
                   help="votes a window's Betti numbers need (default: a majority)")
    p.add_argument("--confirm-boundary-growth", action=argparse.BooleanOptionalAction,
                   default=TOPOLOGY.confirm_boundary_growth,
                   help="under WF, a confident earlier window with part of the boundary confirms")
    p.add_argument("--confirm-merged-components", action=argparse.BooleanOptionalAction,
                   default=TOPOLOGY.confirm_merged_components,
                   help="interior: an earlier window with the same loops and more components confirms")
    p.add_argument("--components-from-agent-groups", action=argparse.BooleanOptionalAction,
                   default=TOPOLOGY.components_from_agent_groups,
                   help="interior: one group of agents and a connected complex give one component; H1 alone judged")
    p.add_argument("--join-met-pieces", action=argparse.BooleanOptionalAction,
                   default=TOPOLOGY.join_met_pieces,
                   help="interior: a complex in pieces whose agents met is one component; its pieces' loops add up")
    p.add_argument("--settle", type=float, default=TOPOLOGY.settle,
                   help="s: random-walk estimates read no events from the first SETTLE s of their phase")
    p.add_argument("--max-encounter-dispersion", type=float, default=TOPOLOGY.max_encounter_dispersion,
                   help="interior: undetermined while the agents' encounter counts over the last 30 s have a "
                        "variance above this times their mean (default: off)")
    p.add_argument("--walk-metric-motions", type=walk_metric_motions_from,
                   default=TOPOLOGY.walk_metric_motions,
                   help="comma-separated motions whose windows use the walk metric (default: RW; '' = the "
                        "time metric everywhere)")
    p.add_argument("--walk-links", type=int, default=TOPOLOGY.walk_links,
                   help="later events of the same agent each event is linked to under the walk metric")
    p.add_argument("--sequence", type=lambda v: tuple(m.strip() for m in v.split(",") if m.strip()),
                   default=AdaptiveParams.sequence,
                   help="the adaptive policy's motions in order, comma-separated (AdaptiveParams.sequence; "
                        "after the last it repeats the last two)")
    p.add_argument("--max-floor", type=float, default=TOPOLOGY.max_floor,
                   help="s: the significance rule's feature floor is at most this (TopologyParams.max_floor; "
                        "default: the scale-free floor alone)")
    p.add_argument("--window-min", type=float, default=TOPOLOGY.window_min,
                   help="s: the shortest window the event-stream rule may choose (TopologyParams.window_min)")
    p.add_argument("--out", type=Path, required=True)
    a = p.parse_args(argv)
    try:
        quorum(a.subsamples, a.subsample_quorum)
    except ValueError as exc:
        p.error(str(exc))
    unknown = [m for m in a.sequence if m not in MOTION_TAU_EXIT]
    if unknown or len(a.sequence) < 2:
        p.error(f"--sequence: two or more of {', '.join(MOTION_TAU_EXIT)} (got {','.join(a.sequence)})")
    trials = map_trials(a.first_arena, a.arenas, a.seeds, a.min_hole, a.max_duration)
    trials += d3_trials(a.d3_seeds, a.max_duration, len(trials))
    trials = [dataclasses.replace(t, subsamples=a.subsamples, subsample_quorum=a.subsample_quorum,
                                  confirm_boundary_growth=a.confirm_boundary_growth,
                                  confirm_merged_components=a.confirm_merged_components,
                                  components_from_agent_groups=a.components_from_agent_groups,
                                  join_met_pieces=a.join_met_pieces,
                                  settle=a.settle, max_encounter_dispersion=a.max_encounter_dispersion,
                                  walk_metric_motions=a.walk_metric_motions, walk_links=a.walk_links,
                                  sequence=a.sequence, max_floor=a.max_floor, window_min=a.window_min)
              for t in trials]
    tic = time.time()
    with Pool(a.workers) as pool:
        records = []
        for i, r in enumerate(pool.imap_unordered(run_map_trial, trials), 1):
            records.append(r)
            print(f"[{i}/{len(trials)}] {r.get('arena', r.get('error'))} seed {r['seed']}: "
                  f"{r.get('map', {}).get('text', '')} correct={r.get('correct')} ({r.get('wall_time', 0):.0f} s)",
                  file=sys.stderr, flush=True)
            a.out.write_text(json.dumps(records, indent=1) + "\n")
    gen = [r for r in records if r["arena_seed"] >= 0]
    d3 = [r for r in records if r["arena_seed"] < 0]
    if gen:
        print(map_markdown(map_table(gen), f"generated arenas {a.first_arena}-{a.first_arena + a.arenas - 1}, "
                                        f"seeds {a.seeds}"))
    if d3:
        print(map_markdown(map_table(d3), f"D3, seeds {a.d3_seeds[0]}-{a.d3_seeds[-1]}"))
    print(f"{len(records)} runs in {time.time() - tic:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
