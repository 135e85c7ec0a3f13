"""The launcher's memory log: real /proc samples of a process tree, bounded by halving, the soak figures."""
from __future__ import annotations

import subprocess
import sys

import pytest

from swarm_topo_ros.launch.memory import MemoryLog, descendants, rss_mb

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")

# a child that holds ~40 MB and starts a grandchild of its own, like the base station and its worker
TREE = ("import subprocess, sys, time; x = bytearray(40 * 2**20); "
        "g = subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(30)']); time.sleep(30)")


def test_a_child_tree_is_sampled_with_its_own_children_and_the_log_stays_bounded():
    proc = subprocess.Popen([sys.executable, "-c", TREE])
    try:
        for _ in range(200):  # until the grandchild is up
            if descendants(proc.pid) and (rss_mb(proc.pid) or 0) > 40:
                break
            subprocess.run(["sleep", "0.05"])
        log = MemoryLog(period=1.0, max_samples=16)
        assert log.maybe_sample(None, {"base_station": proc.pid}, now=0.0)
        assert not log.maybe_sample(1.0, {"base_station": proc.pid}, now=0.5)  # within the period
        for k in range(1, 40):
            log.maybe_sample(10.0 * k, {"base_station": proc.pid}, now=1000.0 * k)
        assert len(log.samples) <= 16 and log.period > 1.0  # halved, and the period doubled with it
        times = [t for t, _ in log.samples]
        assert times == sorted(times) and times[-1] >= 300.0  # the whole run, evenly thinned
        s = log.summary()
        assert set(s) == {"launcher", "base_station", "base_station/python"}, s
        bs = s["base_station"]
        assert bs["peak"] >= bs["end"] > 40 and abs(bs["growth_pct"]) < 5  # it holds its 40 MB, flat
        assert 0 < s["base_station/python"]["peak"] < bs["peak"]
    finally:
        for p, _ in descendants(proc.pid):
            subprocess.run(["kill", str(p)])
        proc.kill()
        proc.wait()


def test_a_growing_process_shows_its_growth_and_gone_processes_are_skipped():
    log = MemoryLog(period=1.0)
    log.samples = [(0.0, {"launcher": 100.0}), (10.0, {"launcher": 100.0}), (30.0, {"launcher": 110.0}),
                   (40.0, {"launcher": 121.0})]
    s = log.summary()["launcher"]
    assert (s["start"], s["quarter"], s["end"], s["peak"]) == (100.0, 100.0, 121.0, 121.0)
    assert s["growth_pct"] == 21.0
    log = MemoryLog()
    assert log.summary() == {} and rss_mb(2**22 + 12345) is None
    log.maybe_sample(5.0, {"gone": 2**22 + 12345}, now=0.0)
    assert set(log.samples[0][1]) == {"launcher"}
    with pytest.raises(ValueError):
        MemoryLog(period=0)
