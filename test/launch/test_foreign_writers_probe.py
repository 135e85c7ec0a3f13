"""Issue 22's probes through the launcher, run small: bench/probe_foreign_writers.py on case2 with 20 agents.

A foreign /clock leaves the phases as they were; forged pairs make the run exit non-zero, "contaminated";
with --tag-auth every forged tag that arrives is refused and the phases equal the clean run's.
"""
from __future__ import annotations

import json
import stat
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("rclpy")
pytest.importorskip("swarm_topo_msgs.msg")

from ros_support import next_domain_id

REPO = Path(__file__).resolve().parents[2]


@pytest.mark.slow
def test_the_foreign_writer_probes_pass_through_the_launcher(tmp_path):
    domains = ",".join(str(next_domain_id()) for _ in range(4))
    proc = subprocess.run(
        [sys.executable, str(REPO / "bench" / "probe_foreign_writers.py"), "--scenario", "case2", "--agents", "20",
         "--duration", "20", "--at", "5", "--pairs", "200", "--realtime-factor", "5", "--domains", domains,
         "--timeout", "120", "--out", str(tmp_path)], capture_output=True, text=True, timeout=600)
    out = json.loads(proc.stdout)
    assert proc.returncode == 0 and out["failed"] == [], out
    assert out["pairs"]["rc"] == 1 and out["pairs"]["status"] == "contaminated"
    assert out["auth"]["tags_rejected"]["not authenticated"] > 0
    assert stat.S_IMODE((tmp_path / "auth" / "tag.key").stat().st_mode) == 0o600
    assert not (tmp_path / "clean" / "tag.key").exists()
