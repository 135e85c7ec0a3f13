"""The compiled contact pairs against scipy's cKDTree (the implementation they replaced), and the onset merge
against its definition."""
import numpy as np
import pytest
from scipy.spatial import cKDTree

from swarm_topo_ros.sim.contact_kernels import contact_keys, match_onsets


def tree_keys(pos: np.ndarray, r: float) -> np.ndarray:
    pairs = cKDTree(pos).query_pairs(r, p=2.0, output_type="ndarray").astype(np.int64).reshape(-1, 2)
    return np.sort(pairs[:, 0] * len(pos) + pairs[:, 1])


@pytest.mark.parametrize("seed", range(6))
def test_pairs_are_the_trees(seed):
    rng = np.random.default_rng(seed)
    n = [2, 30, 250, 400, 1000, 77][seed]
    box = [10.0, 100.0, 500.0, 300.0, 3000.0, 1e6][seed]  # dense to spread far apart (hash collisions)
    pos = rng.random((n, 2)) * box
    if n >= 4:
        pos[1::4] = pos[::4][: len(pos[1::4])] + 25.0 * np.array([np.cos(seed), np.sin(seed)])  # at the threshold
        pos[2] = pos[0]  # two agents at one point
    got = contact_keys(pos, 25.0, n)
    assert np.array_equal(got, tree_keys(pos, 25.0))
    assert np.all(np.diff(got) > 0)


def test_exactly_at_the_threshold_is_a_contact_and_beyond_it_is_not():
    pos = np.array([[0.0, 0.0], [25.0, 0.0], [0.0, np.nextafter(25.0, 30.0)], [-7.0, -24.0]])
    assert contact_keys(pos, 25.0, 4).tolist() == [0 * 4 + 1, 0 * 4 + 3]  # |(-7, -24)| = 25 exactly
    assert tree_keys(pos, 25.0).tolist() == [1, 3]


def test_fewer_than_two_agents_have_no_pairs():
    assert contact_keys(np.zeros((1, 2)), 25.0, 1).size == 0
    assert contact_keys(np.zeros((0, 2)), 25.0, 0).size == 0


def test_onsets_remember_recent_pairs_and_forget_old_ones():
    empty_k, empty_t = np.zeros(0, dtype=np.int64), np.zeros(0)
    on, k, t = match_onsets(np.array([3, 7]), 0.0, empty_k, empty_t, 0.0, True, 0.0, 1e-9)
    assert on.size == 0 and k.tolist() == [3, 7] and t.tolist() == [0.0, 0.0]  # the first step has no onsets
    on, k, t = match_onsets(np.array([5, 7]), 0.1, k, t, 0.0, False, 0.0, 1e-9)
    assert on.tolist() == [5] and k.tolist() == [5, 7] and t.tolist() == [0.1, 0.1]  # 3 ended: rearm 0 forgets it
    # with a re-arm time, a pair that parted 0.2 s ago is remembered and its new contact is no onset
    k, t = np.array([2, 5]), np.array([0.3, 0.1])
    on, k2, t2 = match_onsets(np.array([5, 9]), 0.4, k, t, 0.3, False, 0.5, 1e-9)
    assert on.tolist() == [9] and k2.tolist() == [2, 5, 9] and t2.tolist() == [0.3, 0.4, 0.4]
