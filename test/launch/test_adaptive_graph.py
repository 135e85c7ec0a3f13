"""``--controller adaptive`` through the launcher: the node graph takes the closed loop's decisions exactly."""
from __future__ import annotations

import json

import pytest

pytest.importorskip("rclpy")
pytest.importorskip("swarm_topo_msgs.msg")

from ros_support import next_domain_id

from swarm_topo_ros.control.adaptive import AdaptiveParams
from swarm_topo_ros.launch.runner import LaunchError, LaunchOptions, launch, phase_table, resolve_scenario
from swarm_topo_ros.protocol.closed_loop import run_loop
from swarm_topo_ros.sim.arena import load_arena

#: small and fast: 60 agents on d3, phases of 20-40 s, at most 150 s (about 10 s wall)
FAST = {"min_phase": 20.0, "max_phase": 40.0, "max_duration": 150.0}


def test_adaptive_run_reproduces_the_closed_loop(tmp_path):
    out = tmp_path / "run"
    lines: list[str] = []
    code = launch(LaunchOptions(out=out, scenario="switching", controller="adaptive", adaptive=FAST, agents=60,
                                seed=3, domain_id=next_domain_id(), figures=False, run_timeout=120.0,
                                progress_period=0.0), log=lines.append)
    assert code == 0, "\n".join(lines[-30:])
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "complete" and s["controller"] == "adaptive" and s["arena"] == "d3"
    assert s["tags_published"] == s["tags_received"] > 0
    ref = run_loop(load_arena("d3"), 60, controller="adaptive", adaptive=AdaptiveParams(**FAST), seed=3)
    assert len(ref.phases) >= 3
    got = [(p["name"], p["motion"], p["t_start"], p["t_end"], tuple(p["betti"]), p["n_events"]) for p in s["phases"]]
    want = [(p.name, p.motion, p.t_start, p.t_end, p.betti, p.n_events) for p in ref.phases]
    assert got == want
    assert all(p["n_switched"] == 60 and p["n_failed"] == 0 and p["paper"] is None for p in s["phases"])
    # the emulator stopped where the controller finished, not at max_duration
    assert s["sim_time_s"] == ref.phases[-1].t_end
    # one periodic barcode per 10 s and one phase-end barcode per phase: an extended
    # phase (same index, later t_end) got no spurious phase-end barcode
    assert s["n_barcodes"] == round(s["sim_time_s"] / 10.0) + len(want)
    assert {k: s["map"][k] for k in ref.map} == ref.map and s["map"]["correct"] == ref.map_correct
    table = phase_table(s).splitlines()
    assert "paper" not in table[0] and len(table) == 1 + len(want)


def test_adaptive_options_are_checked(tmp_path):
    sched = tmp_path / "s.yaml"
    sched.write_text("- {name: A, motion: WF, t_start: 0, t_end: 10}\n")
    lines: list[str] = []
    assert launch(LaunchOptions(out=tmp_path / "x", controller="adaptive", schedule=sched), log=lines.append) == 2
    assert "--controller adaptive decides the phases itself: leave --schedule out" in lines[-1]
    for opt, words in [
        (dict(controller="adaptive", scenario="case2"), "switching scenario"),
        (dict(controller="adaptive", adaptive={"max_phse": 3.0}), "unknown adaptive parameter 'max_phse'"),
        (dict(controller="adaptive", adaptive={"stable_updates": 2.5}), "expected int"),
        (dict(controller="adaptive", adaptive={"sequence": ("NM", "FLY")}), "sequence"),
        (dict(controller="adaptive", adaptive={"min_phase": 40.0, "max_phase_rw": 30.0}), "max_phase_rw"),
        (dict(controller="adaptive", barcode_period=0.25), "multiple of the time step"),
        (dict(adaptive={"min_phase": 1.0}), "--controller adaptive"),
        (dict(controller="pid"), "unknown controller"),
    ]:
        with pytest.raises(LaunchError, match=words):
            resolve_scenario(LaunchOptions(out=tmp_path / "x", **opt))
    sc = resolve_scenario(LaunchOptions(out=tmp_path / "x", controller="adaptive", arena="d2", duration=95.0))
    assert sc.phases == () and sc.arena == "d2" and sc.adaptive.max_duration == 95.0
    assert sc.duration == 100.0 and sc.first_tau_exit == 7.69  # up to the next barcode time; NM first
