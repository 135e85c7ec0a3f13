"""The swarm's spread from its encounters: Fisher's index of dispersion of the agents' encounter counts, and the
interior rule that makes an estimate of an unevenly spread swarm undetermined."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from swarm_topo_ros.defaults import TOPOLOGY
from swarm_topo_ros.events import Events
from swarm_topo_ros.topology.pipeline import estimate, events_needed_from, plan_estimate
from swarm_topo_ros.topology.significance import (
    CONFIDENT,
    REASON_UNEVEN,
    UNDETERMINED,
    Significance,
    check_spread,
)
from swarm_topo_ros.topology.spread import encounter_dispersion
from swarm_topo_ros.topology.synthetic import random_walk_stream


def _poisson_events(rates: np.ndarray, span: float, seed: int) -> Events:
    """Encounters of agents meeting at their own rates (1/s): each event pairs two agents drawn by rate."""
    rng = np.random.default_rng(seed)
    n_ev = int(rates.sum() * span / 2)
    p = rates / rates.sum()
    a = rng.choice(rates.size, n_ev, p=p)
    b = rng.choice(rates.size, n_ev, p=p)
    keep = a != b
    return Events.from_arrays(np.sort(rng.uniform(0.0, span, int(keep.sum()))), a[keep], b[keep])


def test_even_encounters_are_poisson_and_uneven_ones_over_dispersed():
    even = _poisson_events(np.full(600, 1.0), 30.0, 0)
    uneven = _poisson_events(np.r_[np.full(300, 0.4), np.full(300, 1.6)], 30.0, 0)  # one half four times denser
    d_even, d_uneven = encounter_dispersion(even, 0.0, 30.0), encounter_dispersion(uneven, 0.0, 30.0)
    assert 0.8 < d_even < 1.3  # a Poisson count: variance = mean
    assert d_uneven > 4.0  # the density contrast: variance grows with its square
    part = even.in_window(0.0, 10.0)  # only the span's encounters count, each for both of its agents
    _, counts = np.unique(np.concatenate([part.a, part.b]), return_counts=True)
    assert encounter_dispersion(even, 0.0, 10.0) == pytest.approx(counts.var() / counts.mean())
    assert encounter_dispersion(even, 0.0, 10.0) != pytest.approx(d_even)
    assert math.isnan(encounter_dispersion(Events.from_arrays([1.0], [0], [1]), 0.0, 0.5))  # no agent seen
    assert math.isnan(encounter_dispersion(Events.empty(), 0.0, 1.0))


def test_check_spread_makes_an_uneven_swarm_undetermined_and_keeps_the_betti_numbers():
    sig = Significance((1, 2), CONFIDENT, 0.9)
    out = check_spread(sig, 5.0, 3.0)
    assert out.betti == (1, 2) and out.verdict == UNDETERMINED and out.confidence == 0.49
    assert out.reasons == [REASON_UNEVEN]
    assert check_spread(sig, 2.5, 3.0) is sig and check_spread(sig, float("nan"), 3.0) is sig
    assert check_spread(sig, 50.0, None) is sig  # off


def test_the_estimate_reads_the_spread_span_and_judges_only_interior_windows():
    ev = random_walk_stream(n_agents=200, box=600.0, duration=100.0)
    on = dataclasses.replace(TOPOLOGY, window=10.0, window_agent_events=None, n_landmarks=60,
                             max_encounter_dispersion=0.5)  # every real swarm is more dispersed than that
    assert events_needed_from(90.0, 100.0, 0.0, on) == 70.0  # 30 s back, past the confirming window
    assert events_needed_from(90.0, 100.0, 80.0, on) == 80.0  # not before the phase
    assert events_needed_from(90.0, 100.0, 0.0, TOPOLOGY) == 80.0
    plan = plan_estimate(ev, on, t_end=100.0, seed=3, t_min=85.0, motion="RW")
    assert plan.spread_from == 85.0 and plan_estimate(ev, TOPOLOGY, t_end=100.0).spread_from is None
    rw = estimate(ev, on, t_end=100.0, seed=3, t_min=20.0, motion="RW")
    assert rw.verdict == UNDETERMINED and REASON_UNEVEN in rw.reasons
    off = estimate(ev, dataclasses.replace(on, max_encounter_dispersion=None), t_end=100.0, seed=3, t_min=20.0,
                   motion="RW")
    assert off.betti == rw.betti and REASON_UNEVEN not in off.reasons
    wf = estimate(ev, on, t_end=100.0, seed=3, t_min=20.0, motion="WF")  # the boundary: not judged by the spread
    assert REASON_UNEVEN not in wf.reasons
