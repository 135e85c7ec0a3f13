"""bench/policy_replay.py: this tree's policy fed a stored run's barcodes makes that run's map again."""
from __future__ import annotations

import dataclasses

from bench_support import load_bench

from swarm_topo_ros.control.adaptive import AdaptiveParams
from swarm_topo_ros.study.map_study import MapTrial, run_map_trial


def test_a_replay_reproduces_the_run_and_a_changed_policy_diverges_or_stops_early():
    b = load_bench("policy_replay")
    rec = run_map_trial(MapTrial(0, 3, 1, 0, 2, max_duration=120.0))
    m, t = b.replay(rec)
    assert m is not None and m.text == rec["map"]["text"] and t == rec["sim_time"]
    kinds = b.stored_decisions(rec)
    assert kinds.count("finish") == 1 and kinds.count("switch") == len(rec["phases"]) - 1
    # a policy that must switch at its first chance switches where the stored run did not: diverged
    eager = dataclasses.replace(AdaptiveParams(max_duration=120.0), max_phase=10.0)
    m2, t2 = b.replay(rec, eager)
    assert kinds[0] == "extend"  # no phase ends at its first barcode (min_phase)
    assert m2 is None and t2 == 10.0
