"""Issue 22's soak, run small: bench/soak.py through the launcher, lossless, with every process's memory."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("rclpy")
pytest.importorskip("swarm_topo_msgs.msg")

from ros_support import next_domain_id

REPO = Path(__file__).resolve().parents[2]


@pytest.mark.slow
def test_the_soak_script_runs_lossless_and_reports_every_processs_memory(tmp_path):
    # 2 x 20 s with 30 agents at 2x real time: too short to judge a leak (the 2000 s soak is bench/README.md's),
    # long enough that every process is sampled in each quarter; the growth bound is the script's, loosened here
    proc = subprocess.run(
        [sys.executable, str(REPO / "bench" / "soak.py"), "--phases", "2", "--phase-s", "20", "--agents", "30",
         "--realtime-factor", "2", "--max-growth", "50", "--domain", str(next_domain_id()), "--out", str(tmp_path)],
        capture_output=True, text=True, timeout=300)
    out = json.loads(proc.stdout)
    assert proc.returncode == 0, out
    assert out["status"] == "complete" and out["lossless"] and out["tags_published"] > 0
    assert {"launcher", "emulator", "base_station", "controller"} <= set(out["memory_mb"])
    for name, m in out["memory_mb"].items():
        assert 0 < m["start"] <= m["peak"] and m["end"] <= m["peak"], (name, m)
    assert [p[0] for p in out["phases"]] == ["P0", "P1"]
    assert (tmp_path / "run" / "logs" / "memory.json").exists()
    assert (tmp_path / "run" / "logs" / "ground_truth_frames.f64").stat().st_size > 0
