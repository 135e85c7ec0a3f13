"""The paper's switching experiment (Table II) through the real node graph, with recording.

250 biobot nodes, the base station, the controller and the recorder as
separate processes for 400 s of sim time (about 30-45 s on 2 cores), then the
bag is read back and re-analysed offline.
"""
from __future__ import annotations

import json
import subprocess
import sys

import pytest

pytest.importorskip("rclpy")
pytest.importorskip("swarm_topo_msgs.msg")

from ros_support import next_domain_id

from swarm_topo_ros.defaults import TABLE_II_AGENTS, TABLE_II_PHASES
from swarm_topo_ros.launch.runner import LaunchOptions, launch


@pytest.fixture(autouse=True)
def _isolated(tmp_path, monkeypatch):
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    monkeypatch.setenv("ROS_LOG_DIR", str(tmp_path / "ros_log"))


def test_table_two_through_the_graph_recorded_and_reanalysed(tmp_path):
    out, bag = tmp_path / "run", tmp_path / "bag"
    lines: list[str] = []
    code = launch(LaunchOptions(out=out, scenario="switching", domain_id=next_domain_id(), record=bag,
                                figures=False, run_timeout=400.0), log=lines.append)
    assert code == 0, "\n".join(lines[-30:])
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "complete" and s["sim_time_s"] == 400.0 and s["agents"] == TABLE_II_AGENTS
    assert s["tags_published"] > 10_000 and s["tags_published"] == s["tags_received"]
    assert [(p["name"], p["motion"], p["t_start"], p["t_end"]) for p in s["phases"]] == [
        (ph.name, ph.motion, ph.t_start, ph.t_end) for ph in TABLE_II_PHASES]
    assert all(p["n_switched"] == TABLE_II_AGENTS and p["n_failed"] == 0 for p in s["phases"])
    # what the paper found in phase I (only the start region is seen) and the two
    # boundaries of D3 in phase IV (beta_0 of the walls: outer wall and the hole's)
    assert s["phases"][0]["betti"] == [1, 0]
    assert s["phases"][3]["betti"][0] == 2
    assert {k: s["map"]["truth"][k] for k in ("components", "holes", "boundaries", "rooms")} == {
        "components": 1, "holes": [1, 1], "boundaries": [2, 2], "rooms": 2}
    # the periodic barcodes are the map's passage evidence: each counted once, with its phase; a passage claim,
    # if the random walk's barcodes split often enough to make one, is right here (D3 has two rooms)
    assert sum(p["n_periodic"] for p in s["phases"]) == s["n_barcodes"] - len(s["phases"])
    assert all(0 <= p["n_split"] <= p["n_periodic"] for p in s["phases"])
    assert s["map"]["passages"] in (None, 1) and s["map"]["claims_right"].get("passages", True)
    # the launcher read the closed bag back: every published tag, every barcode the monitor saw
    assert s["bag"]["/encounter_tags"] == s["tags_published"] and s["bag"]["tags_missing"] == 0
    assert s["bag"]["/barcodes"] >= len(s["phases"]) and s["problems"] == []

    # the bag holds exactly what was published, and offline analysis of it
    # reproduces the phase-end barcodes the base station published
    env_py = [sys.executable, "-m", "swarm_topo_ros.cli"]
    info = subprocess.run(env_py + ["bag-info", str(bag)], capture_output=True, text=True, timeout=120)
    assert info.returncode == 0, info.stdout + info.stderr
    assert f"Count: {s['tags_published']} " in info.stdout
    ana = tmp_path / "analysis"
    r = subprocess.run(env_py + ["analyze", str(bag), "--no-figures", "--out", str(ana)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    a = json.loads((ana / "summary.json").read_text())
    assert a["n_tags"] == s["tags_published"] and a["lossless"]
    assert [p["betti"] for p in a["phases"]] == [p["betti"] for p in s["phases"]]
