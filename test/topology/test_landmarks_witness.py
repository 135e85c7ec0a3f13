"""Maxmin landmarks on the graph and the lazy witness edge values."""
import numpy as np
import pytest

from swarm_topo_ros.events import Events
from swarm_topo_ros.topology.event_graph import build_event_graph
from swarm_topo_ros.topology.landmarks import maxmin_from_matrix, maxmin_landmarks
from swarm_topo_ros.topology.synthetic import random_walk_stream
from swarm_topo_ros.topology.witness import lazy_witness_edges, lazy_witness_edges_bruteforce, nu_distance


@pytest.fixture(scope="module")
def stream():
    return random_walk_stream(n_agents=60, box=300.0, duration=40.0, seed=1)


def test_maxmin_defining_property(stream):
    g = build_event_graph(stream)
    rng = np.random.default_rng(0)
    cand = np.sort(rng.choice(len(stream), 300, replace=False))
    lm = maxmin_landmarks(g, cand, 25, seed=4)
    full = g.distances(cand, targets=cand)  # (m, m) reference on the same candidates
    assert lm.index.size == 25
    assert np.allclose(lm.distances, full[lm.index])
    for k in range(1, lm.index.size):
        mind = full[lm.index[:k]].min(axis=0)
        assert mind[lm.index[k]] == pytest.approx(mind.max(), abs=1e-12)
        assert lm.pick_radius[k] == pytest.approx(mind.max(), abs=1e-12)
    assert np.all(np.diff(lm.pick_radius[1:]) <= 1e-12)
    # same picks as maxmin on the full matrix from the same first landmark
    assert np.array_equal(maxmin_from_matrix(full, 25, first=int(lm.index[0])), lm.index)
    assert lm.covering_radius == pytest.approx(full[lm.index].min(axis=0).max())


def test_maxmin_reaches_every_component():
    # three disjoint groups of agents: a landmark in each before any second landmark
    parts = [random_walk_stream(n_agents=12, box=120.0, duration=20.0, seed=s) for s in range(3)]
    ev = Events.concatenate([Events(p.t, p.a + 100 * k, p.b + 100 * k) for k, p in enumerate(parts)])
    g = build_event_graph(ev)
    k, lab = g.components()
    assert k >= 3
    lm = maxmin_landmarks(g, np.arange(len(ev)), k + 2, seed=0)
    assert len(set(lab[lm.index[:k]].tolist())) == k
    assert np.all(np.isinf(lm.pick_radius[:k])) and np.all(np.isfinite(lm.pick_radius[k:]))


def test_maxmin_few_distinct_points():
    ev = Events.from_arrays([1.0, 1.0, 1.0, 2.0], [0, 0, 1, 1], [1, 2, 2, 3])  # first three coincide
    g = build_event_graph(ev)
    lm = maxmin_landmarks(g, np.arange(4), 10, seed=0)
    assert lm.index.size == 2
    assert np.all(lm.min_distance == 0.0)


@pytest.mark.parametrize("nu", [0, 1, 2])
def test_lazy_witness_matches_triple_loop(stream, nu):
    g = build_event_graph(stream)
    rng = np.random.default_rng(nu)
    w = rng.choice(len(stream), 80, replace=False)
    lm = maxmin_landmarks(g, w, 12, seed=1)
    d = lm.distances.copy()
    d[3, :30] = np.inf  # some witnesses do not see landmark 3
    d[5, :] = np.inf
    d[5, 70] = 1.0  # landmark 5 seen by one witness only
    fast = lazy_witness_edges(d, nu)
    slow = lazy_witness_edges_bruteforce(d, nu)
    assert np.array_equal(np.isinf(fast), np.isinf(slow))
    f = np.isfinite(slow)
    assert np.max(np.abs(fast[f] - slow[f])) < 1e-12
    assert np.array_equal(fast, fast.T) and np.all(np.diag(fast) == 0)
    assert np.all(fast[f] >= 0)


def test_lazy_witness_small_by_hand():
    # 3 landmarks, 2 witnesses
    d = np.array([[1.0, 4.0], [2.0, 1.0], [5.0, np.inf]])
    e1 = lazy_witness_edges(d, 1)
    # m = (1, 1); [0,1]: min(max(1,2)-1, max(4,1)-1) = 1; [0,2]: max(1,5)-1 = 4; [1,2]: max(2,5)-1 = 4
    assert e1[0, 1] == 1.0 and e1[0, 2] == 4.0 and e1[1, 2] == 4.0
    e0 = lazy_witness_edges(d, 0)
    assert e0[0, 1] == 2.0 and e0[0, 2] == 5.0
    assert np.array_equal(nu_distance(d, 2), [2.0, 4.0])
    e2 = lazy_witness_edges(d, 2)
    assert e2[0, 1] == 0.0 and e2[0, 2] == 3.0
    assert np.isinf(lazy_witness_edges(np.array([[1.0, np.inf], [np.inf, 1.0]]), 1)[0, 1])


@pytest.mark.parametrize("nu", [0, 1, 2])
def test_repeated_witnesses_change_no_edge(stream, nu):
    """Witnesses at one graph vertex have one column of D: distinct_witnesses keeps the first of each, and
    the lazy witness edges of the distinct columns are those of all of them, bit for bit."""
    from swarm_topo_ros.topology.witness import distinct_witnesses
    g = build_event_graph(stream)
    cand = np.arange(len(stream))
    d = maxmin_landmarks(g, cand, 30, seed=1).distances
    dup = np.concatenate([d, d[:, ::7], d[:, :3]], axis=1)  # repeated columns, out of order
    points = np.concatenate([g.vertex, g.vertex[::7], g.vertex[:3]])
    keep = distinct_witnesses(points)
    assert keep.size == np.unique(points).size and np.all(np.diff(keep) > 0)
    assert np.array_equal(np.unique(points[keep]), np.unique(points))
    np.testing.assert_array_equal(lazy_witness_edges(dup[:, keep], nu), lazy_witness_edges(dup, nu))
