"""End to end through the launcher: emulator, base station and controller as separate processes."""
from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("rclpy")
pytest.importorskip("swarm_topo_msgs.msg")

from ros_support import next_domain_id

from swarm_topo_ros.launch.runner import LaunchOptions, launch, resolve_scenario, ros_args

TWO_PHASES = "- {name: A, motion: WF, t_start: 0, t_end: 10}\n- {name: B, motion: RW, t_start: 10, t_end: 20}\n"
REPO = Path(__file__).resolve().parents[2]


def test_two_phase_run_writes_a_consistent_summary(tmp_path):
    sched = tmp_path / "two.yaml"
    sched.write_text(TWO_PHASES)
    out = tmp_path / "run"
    lines = []
    code = launch(LaunchOptions(out=out, scenario="case1", agents=40, schedule=sched, domain_id=next_domain_id(),
                                run_timeout=150.0, progress_period=0.1), log=lines.append)
    assert code == 0, "\n".join(lines)
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "complete" and s["problems"] == []
    assert [(p["name"], p["motion"], p["t_start"], p["t_end"]) for p in s["phases"]] == [
        ("A", "WF", 0.0, 10.0), ("B", "RW", 10.0, 20.0)]
    assert s["tags_published"] > 0 and s["tags_published"] == s["tags_received"]
    assert s["sim_time_s"] == 20.0 and s["agents"] == 40 and s["arena"] == "d1"
    for p in s["phases"]:
        assert isinstance(p["betti"], list) and len(p["betti"]) == 2 and all(type(b) is int for b in p["betti"])
        assert p["n_switched"] == 40 and p["n_failed"] == 0
        assert p["n_events"] > 0 and p["intervals"]
        assert p["paper"] is None  # own schedule: not the paper's experiment
    assert [p["truth"] for p in s["phases"]] == [[1, 1], [1, 0]]  # d1: boundary (WF) and region (RW)
    for p in s["phases"]:
        # the verdict from the barcode, judged against what the swarm covered (emulator's ground truth)
        assert p["verdict"] in ("confident", "undetermined") and 0.0 <= p["confidence"] <= 1.0
        assert p["verdict"] == "confident" or p["reasons"]
        assert p["explored"]["kind"] == ("boundary" if p["motion"] == "WF" else "interior")
        assert p["explored"]["window"] == p["window"]
        lo, hi = p["explored"]["b1_range"]
        assert p["correct"] == (p["betti"][0] == p["explored_truth"][0] and lo <= p["betti"][1] <= hi)
    # 40 agents clustered at the centre of d1 for 10 s of WF: the swarm has not reached the wall yet
    assert s["phases"][0]["explored"]["explored_fraction"] < 1.0
    assert s["wall_time_s"] > 0 and s["realtime_factor"] > 0
    # start-up stages from the emulator's and controller's timing files, stepping, barcode latency
    st = s["startup_s"]
    assert all(isinstance(st[k], float) and st[k] >= 0 for k in (
        "processes_s", "node_creation_s", "discovery_s", "first_step_s", "total_s", "phase0_received_s",
        "subscribers_matched_s")), st
    # the controller's own clock reading: it may see the last service a few ms before the emulator notes "created"
    assert isinstance(st["controller_ready_s"], float) and st["controller_ready_s"] > -0.5, st
    assert st["total_s"] >= st["processes_s"] + st["node_creation_s"] + st["discovery_s"] - 0.01
    assert 0 < s["step_wall_s"] <= s["wall_time_s"]
    lat = s["barcode_latency_s"]
    assert lat["n"] >= 2 and 0 <= lat["median"] <= lat["max"] and lat["phase_end"]["max"] is not None
    # CPU s of each process's whole life: every child was reaped by the launcher; the processes' imports
    # alone take well over 0.1 s, and a process cannot use more than the 2 cores x wall time of the run
    cpu = s["cpu_s"]
    assert set(cpu) == {"base_station", "controller", "emulator", "launcher"}, cpu
    assert all(0.1 < cpu[k] < (os.cpu_count() or 1) * (s["wall_time_s"] + 60) for k in cpu), cpu
    # the children run the launcher's Fast DDS profile (no local endpoint matching)
    assert "fastdds.ignore_local_endpoints" in (out / "fastdds_profile.xml").read_text()
    assert (out / "barcodes.png").stat().st_size > 1000
    assert (out / "schedule.yaml").exists() and (out / "logs" / "emulator.err").exists()
    assert any(line.startswith("[") and "tags published" in line for line in lines)  # progress was shown
    assert lines[-1].startswith("complete: 20 s of sim time")


def test_bad_options_are_refused_before_starting_anything(tmp_path):
    lines = []
    bad = tmp_path / "bad.yaml"
    bad.write_text("- {name: A, motion: WF, t_start: 0, t_end: 10.05}\n")
    assert launch(LaunchOptions(out=tmp_path / "o", schedule=bad), log=lines.append) == 2
    assert "not a multiple of dt" in lines[-1] and not (tmp_path / "o").exists()
    bag = tmp_path / "bag"
    bag.mkdir()
    assert launch(LaunchOptions(out=tmp_path / "o", record=bag), log=lines.append) == 2
    assert "already exists" in lines[-1]
    ok = tmp_path / "ok.yaml"
    ok.write_text(TWO_PHASES)
    with pytest.raises(ValueError, match="disagrees with the schedule"):
        resolve_scenario(LaunchOptions(out=tmp_path, schedule=ok, duration=5.0))
    sc = resolve_scenario(LaunchOptions(out=tmp_path, scenario="switching", duration=200.0))
    assert [(p.t_start, p.t_end) for p in sc.phases] == [(0.0, 20.0), (20.0, 75.0), (75.0, 150.0), (150.0, 200.0)]
    assert sc.paper is not None and sc.agents == 250 and sc.arena == "d3"
    assert ros_args({"a": 1, "b": 2.0, "c": float("inf"), "d": True, "e": "d3"}) == [
        "--ros-args", "-p", "a:=1", "-p", "b:=2.0", "-p", "c:=.inf", "-p", "d:=true", "-p", "e:='d3'"]


def test_a_child_that_dies_is_reported_with_its_exit_code_and_stderr(tmp_path):
    # a base station with an invalid parameter exits 2 at start-up with an error message
    out = tmp_path / "run"
    lines = []
    code = launch(LaunchOptions(out=out, scenario="case1", agents=5, duration=5.0, domain_id=next_domain_id(),
                                run_timeout=60.0, progress_period=0.0, figures=False,
                                extra={"base_station": {"barcode_period": -1.0}}), log=lines.append)
    assert code == 1
    text = "\n".join(lines)
    assert "base_station died (exit code 2)" in text and "bad base_station parameters" in text
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "child died" and "base_station exited with code 2" in s["problems"][0]


def test_ctrl_c_stops_every_child(tmp_path):
    out = tmp_path / "run"
    env = dict(os.environ, PYTHONPATH=str(REPO))
    proc = subprocess.Popen([sys.executable, str(REPO / "launch_scripts" / "swarm_launch.py"), "--scenario", "case2",
                             "--agents", "20", "--duration", "86400", "--realtime-factor", "5",
                             "--domain-id", str(next_domain_id()), "--no-figures", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env, text=True)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not (out / "logs" / "emulator.err").exists():
        time.sleep(0.2)
    stepping = re.compile(r"sim t = [1-9]")
    while time.monotonic() < deadline and not stepping.search((out / "logs" / "emulator.err").read_text()):
        time.sleep(0.2)  # the emulator is stepping (its progress log shows a sim time > 0)
    time.sleep(1.0)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "interrupted" and 0 < s["sim_time_s"] < 86400
    assert "sim t" in stderr  # progress was shown
    assert processes_with_env(f"ROS_LOG_DIR={out / 'ros_log'}") == []  # no node process of this run is left


def processes_with_env(entry: str) -> list[int]:
    """Pids of the processes whose environment holds ``entry`` (``NAME=value``)."""
    pids = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                env = (d / "environ").read_bytes().split(b"\0")
            except OSError:
                continue
            if entry.encode() in env:
                pids.append(int(d.name))
    return pids


def test_a_sharded_recorded_run_is_complete_with_every_shard_in_the_bag(tmp_path):
    """``--tag-shards 2 --record``: the launcher's bag check counts every shard's tags (it once read only
    /encounter_tags and called a whole bag incomplete)."""
    from swarm_topo_ros.bag import open_bag, read_tags

    out, bag = tmp_path / "run", tmp_path / "bag"
    lines = []
    code = launch(LaunchOptions(out=out, scenario="case1", agents=20, duration=20.0, tag_shards=2, record=bag,
                                domain_id=next_domain_id(), run_timeout=150.0, progress_period=0.0, figures=False),
                  log=lines.append)
    assert code == 0, "\n".join(lines)
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "complete" and s["problems"] == [] and s["tag_shards"] == 2
    b = open_bag(bag)
    assert b.tag_topics == ["/encounter_tags/shard_0", "/encounter_tags/shard_1"]
    assert read_tags(b)[0].size == s["tags_published"] == s["tags_received"] > 0
