"""The compiled loops against scipy's Dijkstra and the numpy definition: the same floats, bit for bit."""
import numpy as np
import pytest
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from swarm_topo_ros.topology.event_graph import build_event_graph
from swarm_topo_ros.topology.kernels import _workspace, maxmin_rows, sssp
from swarm_topo_ros.topology.synthetic import random_walk_stream
from swarm_topo_ros.topology.witness_kernels import lazy_witness_minmax, witness_offsets


def _random_graph(n: int, deg: int, weights, seed: int) -> csr_matrix:
    rng = np.random.default_rng(seed)
    u = rng.integers(n, size=n * deg)
    v = rng.integers(n, size=n * deg)
    keep = u != v
    u, v = u[keep], v[keep]
    w = weights(rng, u.size)
    g = csr_matrix((np.r_[w, w], (np.r_[u, v], np.r_[v, u])), shape=(n, n))
    g.sum_duplicates()
    return g


GRIDDED = lambda rng, k: np.round(rng.uniform(0.1, 8.0, k), 1)  # noqa: E731 - the simulator's 0.1 s steps
SPREAD = lambda rng, k: np.r_[1e-7, rng.uniform(1e-3, 10.0, k - 1)]  # noqa: E731 - a weight too fine for buckets


@pytest.mark.parametrize("weights", [GRIDDED, SPREAD], ids=["buckets", "heap"])
def test_sssp_equals_scipy_dijkstra(weights):
    for seed in range(4):
        g = _random_graph(300 + 50 * seed, 2, weights, seed)  # sparse: several components
        head = _workspace(g.indptr, g.indices, g.data)[1]  # the queue the kernels use on this graph
        assert (head.size > 0) == (weights is GRIDDED)
        for src in (0, 17, 123):
            ref = dijkstra(g, directed=True, indices=src)
            assert np.array_equal(sssp(g.indptr, g.indices, g.data, src), ref)


def _maxmin_scipy(g: csr_matrix, cand_v: np.ndarray, first: int, n_l: int):
    """Maxmin as the definition: one scipy Dijkstra per landmark."""
    index, rows, mind, radius = [first], [], np.full(cand_v.size, np.inf), [np.inf]
    while True:
        rows.append(dijkstra(g, directed=True, indices=int(cand_v[index[-1]]))[cand_v])
        np.minimum(mind, rows[-1], out=mind)
        if len(index) >= n_l:
            break
        nxt = int(np.argmax(mind))
        if mind[nxt] <= 0.0:
            break
        index.append(nxt)
        radius.append(float(mind[nxt]))
    return np.array(index), np.vstack(rows), mind, np.array(radius)


@pytest.mark.parametrize("weights", [GRIDDED, SPREAD], ids=["buckets", "heap"])
def test_maxmin_rows_equals_the_scipy_definition(weights):
    g = _random_graph(400, 2, weights, 5)
    rng = np.random.default_rng(1)
    cand_v = rng.choice(400, 150, replace=False).astype(np.int64)
    got = maxmin_rows(g.indptr, g.indices, g.data, cand_v, 3, 40)
    for a, b in zip(got, _maxmin_scipy(g, cand_v, 3, 40)):
        assert np.array_equal(a, b)


def test_maxmin_rows_on_an_event_graph_and_stopping_early():
    ev = random_walk_stream(n_agents=40, box=250.0, duration=30.0, seed=2)
    adj = build_event_graph(ev).adjacency
    cand_v = np.arange(adj.shape[0], dtype=np.int64)
    got = maxmin_rows(adj.indptr, adj.indices, adj.data, cand_v, 0, 60)
    for a, b in zip(got, _maxmin_scipy(adj, cand_v, 0, 60)):
        assert np.array_equal(a, b)
    # two candidates on one vertex: after it and the other vertex, everything is at 0
    two = np.array([5, 5, 9], dtype=np.int64)
    index, rows, mind, radius = maxmin_rows(adj.indptr, adj.indices, adj.data, two, 0, 10)
    assert index.tolist() == [0, 2] and np.all(mind == 0.0) and rows.shape == (2, 3)


@pytest.mark.parametrize("n_l", [2, 5, 8, 30])
def test_lazy_witness_minmax_equals_numpy(n_l):
    """Every landmark count: pairs taken four at a time and the pairs left over."""
    rng = np.random.default_rng(3)
    f = rng.exponential(size=(n_l, 200))
    f[1, :50] = np.inf  # witnesses that do not see landmark 1
    f[-1] = np.inf  # a landmark no witness sees
    e = lazy_witness_minmax(f)
    ref = np.maximum(f[:, None, :], f[None, :, :]).min(axis=2)
    off = ~np.eye(n_l, dtype=bool)
    assert np.array_equal(e[off], ref[off])
    assert np.all(np.isinf(e[-1][off[-1]])) and np.all(np.isinf(np.diag(e)))


@pytest.mark.parametrize("n_cells", [1, 3, 32, 500])
def test_lazy_witness_minmax_pruned_by_cells_equals_numpy(n_cells):
    """Witnesses of a plane (compact cells, so most cells are skipped), a second component no landmark of
    the first sees, -inf offsets, cells left empty, and more cells than landmarks."""
    rng = np.random.default_rng(7)
    lm, wit = rng.random((60, 2)), rng.random((900, 2))
    d = np.linalg.norm(lm[:, None, :] - wit[None, :, :], axis=2)
    d[:40, 600:] = np.inf  # witnesses 600.. are in another component, with landmarks 40..
    d[40:, :600] = np.inf
    _, f = witness_offsets(np.ascontiguousarray(d), 2)
    f[5, 10] = -np.inf  # a witness seen by one landmark
    e = lazy_witness_minmax(f, n_cells)
    ref = np.maximum(f[:, None, :], f[None, :, :]).min(axis=2)
    np.fill_diagonal(ref, np.inf)
    assert np.array_equal(e, ref)
    assert np.isinf(e[0, 50]) and np.isfinite(e[0, 1]) and np.isfinite(e[41, 50])


@pytest.mark.parametrize("nu", [1, 2])
def test_witness_offsets_equal_numpy_partition(nu):
    """Ties (distances on a 0.5 s grid), witnesses that see no landmark or one, and -inf offsets."""
    rng = np.random.default_rng(nu)
    d = np.round(rng.random((9, 400)) * 4) / 2
    d[rng.random(d.shape) < 0.3] = np.inf
    d[:, :5] = np.inf  # seen by no landmark
    d[0, 5], d[1:, 5] = 1.0, np.inf  # seen by one
    m, f = witness_offsets(d, nu)
    ref_m = np.partition(d, nu - 1, axis=0)[nu - 1]
    with np.errstate(invalid="ignore"):
        ref_f = d - ref_m[None, :]
    ref_f[~np.isfinite(d) | np.isnan(ref_f)] = np.inf
    assert np.array_equal(m, ref_m) and np.array_equal(f, ref_f)
    assert nu == 1 or f[0, 5] == -np.inf  # a finite distance less an infinite nu-distance
