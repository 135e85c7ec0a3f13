"""The paper's cases 1-4 and Table II with the shipped defaults (docs/topology.md).

Simulations are shared between tests (module-scope cache) and run on 2
worker processes; the whole file takes ~2 minutes on 2 cores.
"""
from __future__ import annotations

import dataclasses
from functools import lru_cache
from multiprocessing import Pool

import pytest

from swarm_topo_ros.defaults import PAPER_CASES, TABLE_II_AGENTS, TABLE_II_PHASES, TOPOLOGY
from swarm_topo_ros.sim.arena import builtin_arena
from swarm_topo_ros.sim.run import simulate
from swarm_topo_ros.topology.pipeline import estimate

SEEDS = range(5)


def _case_betti(args):
    case, seed = args
    c = PAPER_CASES[case]
    ev = simulate(builtin_arena(c.arena), c.agents, c.duration, c.motion, seed=seed).events
    return estimate(ev, TOPOLOGY, t_end=c.duration, seed=seed).betti


def _table2_betti(seed):
    ev = simulate(builtin_arena("d3"), TABLE_II_AGENTS, TABLE_II_PHASES[-1].t_end, None,
                  phases=TABLE_II_PHASES, seed=seed).events
    out = []
    for ph in TABLE_II_PHASES:
        # the barcode of a phase uses only that phase's events
        p = dataclasses.replace(TOPOLOGY, window=min(TOPOLOGY.window, ph.t_end - ph.t_start))
        out.append(estimate(ev, p, t_end=ph.t_end, seed=seed).betti)
    return out


@lru_cache(maxsize=None)
def case_results() -> dict[tuple[int, int], tuple[int, int]]:
    jobs = [(c, s) for c in PAPER_CASES for s in SEEDS]
    with Pool(2) as pool:
        res = pool.map(_case_betti, jobs, chunksize=1)
    return dict(zip(jobs, res))


@lru_cache(maxsize=None)
def table2_results() -> dict[int, list[tuple[int, int]]]:
    seeds = (1, 2, 3)
    with Pool(2) as pool:
        res = pool.map(_table2_betti, seeds, chunksize=1)
    return dict(zip(seeds, res))


def test_truth_of_the_arenas():
    assert builtin_arena("d1").truth("NM") == (1, 0) and builtin_arena("d1").truth("WF") == (1, 1)
    assert builtin_arena("d2").truth("NM") == (1, 1) and builtin_arena("d2").truth("WF") == (2, 2)
    assert builtin_arena("d3").truth_interior() == (1, 1) and builtin_arena("d3").truth_boundary() == (2, 2)
    for c in PAPER_CASES.values():
        assert builtin_arena(c.arena).truth(c.motion) == c.paper_betti


@pytest.mark.parametrize("case", [1, 2, 3, 4])
def test_fixed_seed_gives_paper_betti(case):
    assert case_results()[(case, 0)] == PAPER_CASES[case].paper_betti


@pytest.mark.parametrize("case", [1, 2, 3, 4])
def test_seed_sweep_at_least_4_of_5(case):
    got = [case_results()[(case, s)] for s in SEEDS]
    ok = sum(b == PAPER_CASES[case].paper_betti for b in got)
    assert ok >= 4, got


def test_case4_finds_two_components():
    # the two rings never meet under WF: two large event components (the filter keeps both)
    got = [case_results()[(4, s)] for s in SEEDS]
    assert sum(b[0] == 2 for b in got) >= 4, got


def test_table2_phase_iv_boundary_of_d3():
    got = [r[3] for r in table2_results().values()]
    assert sum(b == (2, 2) for b in got) >= 2, got
    assert table2_results()[2][3] == (2, 2)


def test_table2_phase_i_one_component_no_hole():
    # the paper's phase I: the swarm has not crossed the passage, NM in the plain octagon
    got = [r[0] for r in table2_results().values()]
    assert all(b == (1, 0) for b in got), got


def test_table2_phase_iii_interior_of_d3():
    got = [r[2] for r in table2_results().values()]
    assert sum(b == (1, 1) for b in got) >= 2, got
