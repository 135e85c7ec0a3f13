"""EstimatePool: the same estimate as in this process, slimmed; a dead worker is named, not hidden."""
from __future__ import annotations

import dataclasses
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from swarm_topo_ros.defaults import TOPOLOGY
from swarm_topo_ros.protocol.barcode_schedule import BarcodeJob, estimate_job
from swarm_topo_ros.protocol.estimate_pool import EstimatePool, EstimateWorkerDied, slim_estimate
from swarm_topo_ros.topology.synthetic import random_walk_stream


@pytest.fixture(scope="module")
def events():
    return random_walk_stream(n_agents=120, box=600.0, duration=120.0)


@pytest.fixture
def pool():
    p = EstimatePool(2)
    yield p
    p.close()


@pytest.mark.parametrize("workers", [1, 2])
def test_same_estimate_as_in_this_process(events, workers):
    job = BarcodeJob(100.0, 60.0, "", "NM", False)
    here = estimate_job(events, job, TOPOLOGY, 3)
    pool = EstimatePool(workers)
    try:
        there = pool.estimate(events, job, TOPOLOGY, 3)
    finally:
        pool.close()
    assert there.betti == here.betti and there.verdict == here.verdict
    assert there.confidence == here.confidence and there.window == here.window
    assert there.previous_window == here.previous_window and there.previous_betti == here.previous_betti
    for dim in (0, 1):
        np.testing.assert_array_equal(there.barcode.intervals(dim), here.barcode.intervals(dim))
    np.testing.assert_array_equal(there.landmark_index, here.landmark_index)
    assert there.witness_distances is None and here.witness_distances is not None
    assert there.previous is not None and there.previous.witness_distances is None


def test_slim_keeps_everything_but_the_witness_distances(events):
    est = estimate_job(events, BarcodeJob(100.0, 60.0, "", "NM", False), TOPOLOGY, 0)
    slim = slim_estimate(est)
    assert slim.witness_distances is None and est.witness_distances is not None  # est itself unchanged
    np.testing.assert_array_equal(slim.edges, est.edges)
    assert slim.significance == est.significance


def test_a_killed_worker_is_named_with_its_exit_code(events, pool):
    job = BarcodeJob(100.0, 60.0, "", "NM", False)
    pool.estimate(events, job, TOPOLOGY, 0)  # the workers are up
    pids = pool.pids
    assert len(pids) == 2 and os.getpid() not in pids
    os.kill(pids[1], signal.SIGKILL)
    with pytest.raises(EstimateWorkerDied, match=rf"died \(pid {pids[1]} exit code -9\)"):
        pool.estimate(events, job, TOPOLOGY, 0)
    with pytest.raises(EstimateWorkerDied, match="closed"):
        pool.estimate(events, job, TOPOLOGY, 0)
    pool.close()  # idempotent


def test_an_error_of_the_estimate_comes_back_as_itself(events, pool):
    bad = dataclasses.replace(TOPOLOGY, nu=5)
    with pytest.raises(ValueError, match="nu must be 0, 1 or 2"):
        pool.estimate(events, BarcodeJob(100.0, 60.0, "", "NM", False), bad, 0)
    assert pool.estimate(events, BarcodeJob(100.0, 60.0, "", "NM", False), TOPOLOGY, 0).betti is not None


_OWNER = """
import time
from swarm_topo_ros.protocol.estimate_pool import EstimatePool
pool = EstimatePool(2)
pool.wait_ready()
print(*pool.pids, flush=True)
time.sleep(60)
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG is Linux only")
def test_the_worker_dies_with_a_killed_owner():
    owner = subprocess.Popen([sys.executable, "-c", _OWNER], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                             text=True)
    try:
        workers = [int(x) for x in owner.stdout.readline().split()]
    finally:
        owner.kill()
        owner.wait()
    assert len(workers) == 2

    def gone(pid: int) -> bool:
        try:
            with open(f"/proc/{pid}/stat") as fh:
                return fh.read().rsplit(") ", 1)[1].split()[0] == "Z"  # exited, not reaped yet
        except FileNotFoundError:
            return True

    end = time.monotonic() + 10.0
    while not all(map(gone, workers)) and time.monotonic() < end:
        time.sleep(0.05)
    alive = [pid for pid in workers if not gone(pid)]
    for pid in alive:
        os.kill(pid, signal.SIGKILL)
    assert not alive, "an estimate worker outlived its killed owner"


_CLOSE_AT_ONCE = """
from swarm_topo_ros.protocol.estimate_pool import EstimatePool
pool = EstimatePool(2)
import os
pids = pool.pids
pool.close()
print(len(pids), *[pid for pid in pids if os.path.exists(f"/proc/{pid}")], flush=True)  # workers still there
"""


def test_a_pool_closed_at_once_reaps_its_workers_and_exits_cleanly():
    """An owner that fails right after start-up (a bad seed bag) closes a pool whose workers are still
    importing, then exits: the workers are reaped in close(), and interpreter exit prints no traceback."""
    for _ in range(3):
        r = subprocess.run([sys.executable, "-c", _CLOSE_AT_ONCE], capture_output=True, text=True, timeout=60)
        assert r.returncode == 0 and "Traceback" not in r.stderr, r.stderr
        started, *left = map(int, r.stdout.split())
        assert started == 2 and left == [], f"workers {left} outlived close()"
