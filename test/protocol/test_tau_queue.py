"""tau_exit switches between two steps (protocol/tau_queue.py)."""
import math

import numpy as np

from swarm_topo_ros.protocol.tau_queue import TauExitQueue


def test_unchanged_values_draw_nothing_and_groups_come_in_agent_order():
    q = TauExitQueue()
    assert not q.request(3, 7.69, 7.69) and not q
    for i in (4, 0, 2):  # requests arrive in any order
        assert q.request(i, math.inf, 7.69)
    assert q.request(1, 0.0, 7.69)
    assert q.request(4, math.inf, math.inf)  # already queued: a re-sent request keeps it queued
    groups = q.drain()
    assert [(a.tolist(), v) for a, v in groups] == [([0, 2, 4], math.inf), ([1], 0.0)]
    assert q.drain() == [] and len(q) == 0


def test_drain_gives_int_indices():
    q = TauExitQueue()
    q.request(5, 0.0, 1.0)
    (agents, value), = q.drain()
    assert agents.dtype == np.int64 and value == 0.0
