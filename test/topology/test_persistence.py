"""Flag-complex persistence and the persistence rule on Euclidean samples."""
import numpy as np
import pytest
from scipy.spatial.distance import cdist

from swarm_topo_ros.topology.persistence import Barcode, describe, flag_persistence, persistent_betti


def circle(rng, n=60, centre=(0.0, 0.0), r=1.0, noise=0.03, jitter=0.3):
    """n points at jittered, evenly spread angles with Gaussian position noise."""
    th = (np.arange(n) + rng.uniform(-jitter, jitter, n)) * 2 * np.pi / n
    p = np.c_[np.cos(th), np.sin(th)] * r + np.asarray(centre)
    return p + rng.normal(0, noise, p.shape)


@pytest.mark.parametrize("seed", range(3))
def test_circle_one_long_h1_bar(seed):
    p = circle(np.random.default_rng(seed))
    bc = flag_persistence(cdist(p, p))
    lengths = bc.lengths(1)
    assert lengths[0] > 1.4  # born near the spacing (~0.1), dies near sqrt(3) r
    assert lengths[0] > 10 * (lengths[1] if lengths.size > 1 else 0.0)
    assert np.isinf(bc.h0[:, 1]).sum() == 1
    assert np.all(np.isfinite(bc.h1))
    assert persistent_betti(bc) == (1, 1)


@pytest.mark.parametrize("seed", range(6))
def test_two_disjoint_circles(seed):
    rng = np.random.default_rng(seed)
    # The rule compares bars with the filtration end (here the diameter, 4 r + gap), so the
    # geometry must satisfy gap >= 0.25 (4 r + gap) (H0) and L1 >= 0.25 (4 r + gap) (H1, L1 ~ 1.6 r):
    # radius 1, gap 1.75 -> end ~5.8, threshold ~1.44, gap bar 1.75, H1 bars ~1.6.
    p = np.vstack([circle(rng, jitter=0.15, noise=0.01), circle(rng, centre=(3.75, 0.0), jitter=0.15, noise=0.01)])
    bc = flag_persistence(cdist(p, p))
    assert persistent_betti(bc) == (2, 2)
    # disconnected version: inf between the circles -> two infinite bars
    d = cdist(p, p)
    d[:60, 60:] = d[60:, :60] = np.inf
    bc = flag_persistence(d)
    assert np.isinf(bc.h0[:, 1]).sum() == 2
    assert persistent_betti(bc) == (2, 2)


@pytest.mark.parametrize("seed", range(3))
def test_filled_disc(seed):
    rng = np.random.default_rng(seed)
    r = np.sqrt(rng.uniform(0, 1, 200))
    th = rng.uniform(0, 2 * np.pi, 200)
    p = np.c_[r * np.cos(th), r * np.sin(th)]
    bc = flag_persistence(cdist(p, p))
    assert persistent_betti(bc) == (1, 0)
    assert bc.lengths(1).max(initial=0.0) < 0.15 * bc.filtration_end


def test_threshold_cut_not_applied():
    # a square 0-1-2-3 with sides 0.5, diagonals 2: H1 bar [0.5, 2) must stay finite
    e = np.array([[0, 0.5, 2, 0.5], [0.5, 0, 0.5, 2], [2, 0.5, 0, 0.5], [0.5, 2, 0.5, 0]])
    bc = flag_persistence(e)
    assert bc.h1.tolist() == [[0.5, 2.0]]
    assert bc.filtration_end == 2.0
    assert np.sort(bc.h0[:, 1]).tolist() == [0.5, 0.5, 0.5, np.inf]
    assert persistent_betti(bc, 0.75) == (1, 1)
    assert persistent_betti(bc, 0.76) == (1, 0)
    assert persistent_betti(bc, 0.25) == (4, 1)


def test_infinite_edges_never_enter():
    e = np.full((3, 3), np.inf)
    np.fill_diagonal(e, 0)
    e[0, 1] = e[1, 0] = 2.0
    bc = flag_persistence(e)
    assert sorted(bc.h0[:, 1].tolist()) == [2.0, np.inf, np.inf]
    assert bc.filtration_end == 2.0


def test_empty_and_describe():
    assert persistent_betti(flag_persistence(np.zeros((0, 0)))) == (0, 0)
    assert persistent_betti(flag_persistence(np.zeros((1, 1)))) == (1, 0)
    assert persistent_betti(Barcode.empty()) == (0, 0)
    assert describe((1, 1)) == "1 component, 1 hole"
    assert describe((2, 2)) == "2 components, 2 holes"
    assert describe((1, 0)) == "1 component, 0 holes"


def test_per_component_rule_judges_each_component_on_its_own_scale():
    # a big circle (radius 3) and a small one (radius 0.5), never connected: globally the small
    # hole (~0.8 long) is short against the big range (~6), per component it is persistent.
    from swarm_topo_ros.topology.persistence import component_persistence, landmark_components
    from swarm_topo_ros.topology.significance import ComponentBars, judge
    rng = np.random.default_rng(0)
    big, small = circle(rng, r=3.0, noise=0.01, jitter=0.1), circle(rng, n=30, r=0.5, noise=0.005, jitter=0.1)
    p = np.vstack([big, small + 20.0])
    d = cdist(p, p)
    d[:60, 60:] = d[60:, :60] = np.inf
    k, lab = landmark_components(d)
    assert k == 2 and np.all(lab[:60] == lab[0]) and np.all(lab[60:] == lab[60]) and lab[0] != lab[60]
    comps = component_persistence(d)
    assert [np.isinf(bc.h0[:, 1]).sum() for bc in comps] == [1, 1]
    assert persistent_betti(flag_persistence(d)) == (2, 1)
    assert judge([ComponentBars.from_barcode(bc) for bc in comps], 1000, 90).betti == (2, 2)
    assert judge([], 0, 0).betti == (0, 0)


def test_ripser_and_gudhi_engines_give_identical_barcodes():
    """The fast default engine (ripser) against the reference (gudhi), with 0 and inf edges."""
    from swarm_topo_ros.topology.persistence import flag_persistence as fp
    rng = np.random.default_rng(7)
    for trial in range(6):
        n = 60 + 20 * trial
        x = rng.normal(size=(n, 3))
        e = np.linalg.norm(x[:, None] - x[None], axis=-1)
        e[e < 0.4] = 0.0  # many edges entering at 0, as nu = 2 lazy witness gives
        if trial % 2:  # two blocks that never meet: infinite H0 bars
            e[: n // 3, n // 3:] = np.inf
            e[n // 3:, : n // 3] = np.inf
        a, b = fp(e, engine="ripser"), fp(e, engine="gudhi")
        for dim in (0, 1):
            ia, ib = a.intervals(dim), b.intervals(dim)
            assert ia.shape == ib.shape
            assert np.allclose(np.sort(ia, axis=0), np.sort(ib, axis=0))
        assert a.filtration_end == b.filtration_end
        assert np.isinf(a.h0[:, 1]).sum() == (2 if trial % 2 else 1)


@pytest.mark.parametrize("blocks", [2, 3, 5])
def test_whole_barcode_of_several_components_is_the_union_of_theirs(blocks):
    """window_persistence computes the components one at a time; the whole barcode it builds from them is
    the one Ripser gives on the whole matrix, value for value (ties and edges at 0 included)."""
    from swarm_topo_ros.topology.persistence import landmark_components, window_persistence
    rng = np.random.default_rng(blocks)
    parts = [circle(rng, n=int(rng.integers(1, 40)), r=float(rng.uniform(0.3, 2.0))) for _ in range(blocks)]
    parts[0] = parts[0][:1]  # one component of a single landmark
    lab = np.concatenate([np.full(len(p), i) for i, p in enumerate(parts)])
    pts = np.vstack(parts)
    e = np.round(cdist(pts, pts), 2)  # ties
    e[e < 0.1] = 0.0
    e[lab[:, None] != lab[None, :]] = np.inf
    order = rng.permutation(len(pts))  # components interleaved in landmark order
    e = e[np.ix_(order, order)]
    assert landmark_components(e)[0] == blocks
    whole, comps = window_persistence(e)
    ref = flag_persistence(e)
    assert len(comps) == blocks
    assert np.array_equal(whole.h0, ref.h0) and np.array_equal(whole.h1, ref.h1)
    assert whole.filtration_end == ref.filtration_end
    assert whole.h1.shape[0] > 0


def test_landmark_components_of_a_complex_whose_every_edge_enters():
    """Every edge finite (zeros included): one component; one landmark: one; none: none."""
    from swarm_topo_ros.topology.persistence import landmark_components

    pts = circle(np.random.default_rng(0), n=30)
    e = np.round(cdist(pts, pts), 1)
    k, lab = landmark_components(e)
    assert k == 1 and lab.tolist() == [0] * 30
    assert landmark_components(np.zeros((1, 1)))[0] == 1
    e[3, 7] = e[7, 3] = np.inf  # one edge that never enters does not split the rest
    assert landmark_components(e)[0] == 1
    assert landmark_components(np.zeros((0, 0)))[0] == 0
