"""A recorder that lags the swarm on purpose loses no tag, and a short bag is reported.

The recorder here is the real node in its own process with a bag writer that
sleeps on every tag (``test/slow_recorder.py``): it takes about 4 ms per tag,
so it lags whatever the machine's load.  The emulator (in process) runs with
``recorder_hold`` as the launcher starts it with ``--record``.  Before the
hold existed, the emulator ran to its end in a few seconds and the recorder's
drain at SIGTERM ended with thousands of tags still unwritten.
"""
from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("swarm_topo_msgs.msg")
from ros_support import Emulation, next_domain_id, ros_env, set_process_env, stop, wait_until
from tag_bags import write_tag_bag

from swarm_topo_ros.bag import bag_info, open_bag, read_tags

SLOW_RECORDER = Path(__file__).resolve().parents[1] / "slow_recorder.py"
DELAY_S = 0.004  # per tag: about 250 tags per wall s


def test_a_lagging_recorder_holds_the_swarm_and_its_bag_has_every_tag(tmp_path):
    domain = next_domain_id()
    set_process_env(tmp_path, domain)
    env = ros_env(tmp_path, domain)
    bag, log = tmp_path / "bag", tmp_path / "recorder.log"
    rec = subprocess.Popen([sys.executable, str(SLOW_RECORDER), str(DELAY_S), str(bag), "--ros-args",
                            "-p", "flush_period:=0.2"], env=env, stdout=open(log, "w"), stderr=subprocess.STDOUT)
    em = Emulation(domain, arena="d2", agents=100, duration=40.0, seed=3, min_tag_subscribers=1,
                   recorder_hold=True)
    try:
        tic = time.monotonic()
        assert em.run(wall_timeout=240.0), "emulator did not finish"
        wall = time.monotonic() - tic
        # the emulator's run ends only once the recorder's /recorder/status says the bag has every tag
        assert em.node.gate.recorder_behind(em.node.t, em.tags_published) is None
        rc = stop(rec, signal.SIGTERM, timeout=60.0)
    finally:
        if rec.poll() is None:
            rec.kill()
            rec.wait()
        em.close()
    assert rc == 0, log.read_text()
    n = em.tags_published
    assert n > 4000  # more than the slow writer takes in the recorder's 10 s drain
    assert wall >= 0.8 * n * DELAY_S  # the swarm waited for the bag
    t, i, j = read_tags(open_bag(bag))
    assert sorted(zip(t.tolist(), i.tolist(), j.tolist())) == sorted(em.published)
    info = bag_info(bag)
    assert info["complete"] and info["tags_missing"] == 0 and info["problems"] == []


def test_bag_info_reports_a_bag_short_of_its_last_status(tmp_path):
    """A bag written here without a third of the tags: bag-info says 'Complete: NO', by how much, and
    does not advise bag-repair (the tags were never written); analyze and replay warn."""
    write_tag_bag(tmp_path / "short", steps=30, keep=20)
    info = bag_info(tmp_path / "short")
    assert info["intact"] and not info["complete"] and info["tags_missing"] == 20
    out = subprocess.run([sys.executable, "-m", "swarm_topo_ros.cli", "bag-info", str(tmp_path / "short")],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 1
    assert "Complete:          NO" in out.stdout and "20 missing (33.3 %)" in out.stdout
    assert "bag-repair" not in out.stdout
    ana = subprocess.run([sys.executable, "-m", "swarm_topo_ros.cli", "analyze", str(tmp_path / "short"),
                          "--no-figures", "--out", str(tmp_path / "ana")], capture_output=True, text=True,
                         timeout=120)
    assert "warning: the bag holds 40 of the 60 tags" in ana.stderr
    assert wait_until(lambda: (tmp_path / "ana" / "summary.json").exists(), 1.0)
    env = ros_env(tmp_path, next_domain_id())
    rep = subprocess.run([sys.executable, "-m", "swarm_topo_ros.cli", "replay", str(tmp_path / "short"),
                          "--timeout", "10", "--out", str(tmp_path / "rep")], capture_output=True, text=True,
                         timeout=120, env=env)
    assert "warning: the bag holds 40 of the 60 tags" in rep.stderr, rep.stdout + rep.stderr
