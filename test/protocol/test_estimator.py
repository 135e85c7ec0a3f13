"""One way to have a job estimated: the in-process estimator is the job's estimate, with the run's agent groups."""
import numpy as np

from swarm_topo_ros.defaults import TOPOLOGY
from swarm_topo_ros.protocol.barcode_schedule import BarcodeJob, estimate_job
from swarm_topo_ros.protocol.estimator import InProcessEstimator, make_estimator
from swarm_topo_ros.topology.agent_groups import run_labels
from swarm_topo_ros.topology.synthetic import random_walk_stream


def test_in_process_estimator_is_the_job_estimate_and_uses_the_labels():
    ev = random_walk_stream(n_agents=60, box=300.0, duration=40.0, seed=3)
    job = BarcodeJob(t_end=40.0, t0=20.0, phase="1", motion="RW", phase_end=True)
    est = make_estimator(0)
    assert isinstance(est, InProcessEstimator)
    labels = run_labels(ev, 40.0)
    a, b = est.estimate(ev, job, TOPOLOGY, 1, labels), estimate_job(ev, job, TOPOLOGY, 1, labels)
    assert a.betti == b.betti and a.verdict == b.verdict and np.array_equal(a.barcode.h1, b.barcode.h1)
    assert labels.size == int(max(ev.a.max(), ev.b.max())) + 1 and np.unique(labels).size == 1  # one swarm
    est.close()
