"""The consecutive-event graph metric equals the brute-force all-pairs metric."""
import numpy as np
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from swarm_topo_ros.events import Events
from swarm_topo_ros.topology.event_graph import brute_force_distances, build_event_graph, full_graph_dense


def random_events(rng, n, n_agents, n_times):
    """Coarse integer-ish times force simultaneous events of one agent; few agents force repeated pairs."""
    i = rng.integers(0, n_agents, n)
    j = (i + rng.integers(1, n_agents, n)) % n_agents
    t = rng.integers(0, n_times, n) * 0.5
    return Events.from_arrays(t, i, j)


def numpy_floyd(g):
    d = g.copy()
    np.fill_diagonal(d, 0.0)
    for k in range(d.shape[0]):
        np.minimum(d, d[:, k:k + 1] + d[k:k + 1, :], out=d)
    return d


def assert_same_metric(d, ref):
    assert np.array_equal(np.isinf(d), np.isinf(ref))
    f = np.isfinite(ref)
    assert np.max(np.abs(d[f] - ref[f]), initial=0.0) < 1e-9


@pytest.mark.parametrize("seed", range(12))
def test_metric_equals_floyd_warshall(seed):
    rng = np.random.default_rng(seed)
    ev = random_events(rng, n=int(rng.integers(5, 70)), n_agents=int(rng.integers(3, 9)), n_times=12)
    g = build_event_graph(ev)
    d = g.distances(np.arange(len(ev)))
    ref = brute_force_distances(ev)
    assert_same_metric(d, ref)
    # independent check of the reference itself (plain numpy Floyd-Warshall)
    assert_same_metric(ref, numpy_floyd(full_graph_dense(ev)))
    assert g.n_edges <= 2 * len(ev)


def test_traps_are_exercised_and_handled():
    """Simultaneous events of one agent and repeated pairs are present, and naive builds get them wrong."""
    rng = np.random.default_rng(3)
    ev = random_events(rng, 60, 4, 10)
    n = len(ev)
    ref = brute_force_distances(ev)
    # naive consecutive graph: zero weights as CSR entries (dropped) and duplicates summed
    order = np.lexsort((np.concatenate([ev.t, ev.t]), np.concatenate([ev.a, ev.b])))
    e = np.concatenate([np.arange(n), np.arange(n)])[order]
    ag = np.concatenate([ev.a, ev.b])[order]
    tt = np.concatenate([ev.t, ev.t])[order]
    s = ag[1:] == ag[:-1]
    u, v, w = e[:-1][s], e[1:][s], tt[1:][s] - tt[:-1][s]
    assert np.sum(w == 0) > 0
    pairs = np.stack([np.minimum(u, v), np.maximum(u, v)], 1)
    assert len(np.unique(pairs, axis=0)) < len(pairs)  # duplicate edges exist
    naive = coo_matrix((np.r_[w, w], (np.r_[u, v], np.r_[v, u])), shape=(n, n)).tocsr()
    naive.eliminate_zeros()
    dn = dijkstra(naive, directed=False)
    assert not np.allclose(np.nan_to_num(dn, posinf=1e9), np.nan_to_num(ref, posinf=1e9))
    d = build_event_graph(ev).distances(np.arange(n))
    assert_same_metric(d, ref)


def test_duplicate_edge_min_not_sum():
    # agents 0 and 1 meet at t=0 and t=3: both agents' chains give the edge (e0, e1), weight 3
    ev = Events.from_arrays([0.0, 3.0, 10.0], [0, 0, 1], [1, 1, 2])
    d = build_event_graph(ev).distances(np.arange(3))
    assert d[0, 1] == pytest.approx(3.0)
    assert d[0, 2] == pytest.approx(10.0)


def test_simultaneous_events_contract():
    # agent 0 meets 1 and 2 at t=5: distance 0; agent 2 then meets 3 at t=7
    ev = Events.from_arrays([5.0, 5.0, 7.0, 1.0], [0, 0, 2, 1], [1, 2, 3, 4])
    g = build_event_graph(ev)
    d = g.distances(np.arange(4))
    assert d[0, 1] == 0.0
    assert d[0, 2] == pytest.approx(2.0)
    assert d[3, 2] == pytest.approx(6.0)  # 1 -> 5 on agent 1, 0 to event 1, 2 on agent 2
    assert g.n_vertices == 3


def test_disconnected_is_inf():
    ev = Events.from_arrays([0.0, 1.0, 0.5, 2.0], [0, 1, 5, 6], [1, 2, 6, 7])
    g = build_event_graph(ev)
    d = g.distances([0, 2])
    assert np.isfinite(d[0, 1]) and np.isinf(d[0, 2]) and np.isinf(d[1, 0])
    assert d[1, 3] == pytest.approx(1.5)
    k, lab = g.components()
    assert k == 2 and lab[0] == lab[1] != lab[2] == lab[3]


def test_targets_and_empty():
    rng = np.random.default_rng(0)
    ev = random_events(rng, 30, 5, 8)
    g = build_event_graph(ev)
    full = g.distances([1, 4, 4])
    sub = g.distances([1, 4, 4], targets=[0, 7, 29])
    assert np.array_equal(sub, full[:, [0, 7, 29]])
    assert np.array_equal(full[1], full[2])
    g0 = build_event_graph(Events.empty())
    assert g0.n_vertices == 0 and g0.distances([]).shape == (0, 0)


@pytest.mark.parametrize("seed", range(4))
def test_csr_is_canonical_and_vertices_follow_first_events(seed):
    """Rows' columns ascending, one entry per vertex pair with the smallest weight of its links, every weight > 0,
    and vertex numbers in the order of each vertex's first event (scipy's component numbering), events in any order."""
    from scipy.sparse.csgraph import connected_components

    rng = np.random.default_rng(seed)
    ev = random_events(rng, 300, 12, 40)
    ev = ev.take(rng.permutation(len(ev)))
    g = build_event_graph(ev)
    adj = g.adjacency
    assert adj.has_canonical_format and np.all(adj.data > 0) and (adj != adj.T).nnz == 0
    first = np.unique(g.vertex, return_index=True)[1]
    assert np.all(np.diff(first) > 0) and g.vertex[0] == 0
    # the same partition of the events as the components of the zero-weight links
    full = full_graph_dense(ev)
    k, lab = connected_components(coo_matrix(full == 0.0), directed=False)
    assert k == g.n_vertices and np.array_equal(lab, g.vertex)
    # each stored weight is the smallest link between the two vertices
    w = np.where(np.isfinite(full) & (full > 0), full, np.inf)
    for u, v, x in zip(*adj.nonzero(), adj.data):
        assert x == w[np.ix_(g.vertex == u, g.vertex == v)].min()


def test_walk_displacement_is_the_run_and_tumble_rms_displacement():
    """The walk metric's weight against a Monte Carlo of the walk it models: runs of exponential duration
    (mean tau) at unit speed in uniformly random directions."""
    from swarm_topo_ros.topology.event_graph_kernels import walk_displacement

    tau, n = 2.0, 20000
    rng = np.random.default_rng(0)
    for dt in (0.5, 2.0, 10.0, 40.0):
        pos = np.zeros((n, 2))
        left = np.full(n, dt)
        while np.any(left > 0):
            run = np.minimum(rng.exponential(tau, n), left)
            ang = rng.uniform(0.0, 2 * np.pi, n)
            pos += run[:, None] * np.stack([np.cos(ang), np.sin(ang)], 1)
            left -= run
        rms = float(np.sqrt(np.mean(np.sum(pos ** 2, axis=1))))
        assert walk_displacement(dt, tau) == pytest.approx(rms, rel=0.03)
    assert walk_displacement(3.7, 0.0) == 3.7  # tau 0: the time metric
    assert walk_displacement(0.01, tau) == pytest.approx(0.01, rel=0.01)  # a straight run
    assert walk_displacement(1e4, tau) == pytest.approx(np.sqrt(2 * tau * 1e4), rel=0.01)  # diffusion


@pytest.mark.parametrize("seed", range(6))
def test_walk_metric_with_every_link_equals_the_all_pairs_walk_metric(seed):
    """With as many links as an agent has events, the walk metric's graph gives the shortest paths of the
    literal construction: every two events of one agent joined by the walk weight of their time apart."""
    from swarm_topo_ros.topology.event_graph_kernels import walk_displacement

    rng = np.random.default_rng(seed)
    ev = random_events(rng, n=int(rng.integers(5, 60)), n_agents=int(rng.integers(3, 8)), n_times=12)
    tau = 2.0
    dense = full_graph_dense(ev)  # |t_i - t_j| where two events share an agent, inf elsewhere
    walk = np.full_like(dense, np.inf)
    shared = np.isfinite(dense)
    walk[shared] = [walk_displacement(x, tau) for x in dense[shared]]
    ref = numpy_floyd(walk)
    g = build_event_graph(ev, walk_tau=tau, links=len(ev))
    assert_same_metric(g.distances(np.arange(len(ev))), ref)
    # one link per event is a longer metric (the chain through the events between), never a shorter one
    chain = build_event_graph(ev, walk_tau=tau, links=1).distances(np.arange(len(ev)))
    f = np.isfinite(ref)
    assert np.all(chain[f] >= ref[f] - 1e-9) and np.array_equal(np.isinf(chain), np.isinf(ref))
