"""Encounter onsets against a brute-force O(N^2) reference."""
import dataclasses

import numpy as np
import pytest

from swarm_topo_ros.defaults import ENCOUNTER
from swarm_topo_ros.sim.arena import builtin_arena
from swarm_topo_ros.sim.encounters import EncounterDetector
from swarm_topo_ros.sim.motion import Swarm


def brute_force_onsets(frames, times, threshold, rearm):
    """Reference: onsets by full distance matrices and per-pair bookkeeping."""
    n = frames.shape[1]
    last = {}
    prev_t = None
    out = []
    for t, pos in zip(times, frames):
        d = np.linalg.norm(pos[:, None] - pos[None], axis=-1)
        for i in range(n):
            for j in range(i + 1, n):
                if d[i, j] < threshold:
                    if prev_t is not None:
                        lt = last.get((i, j), -np.inf)
                        if lt < prev_t - 1e-9 and t - lt > rearm + 1e-9:
                            out.append((t, i, j))
                    last[(i, j)] = t
        prev_t = t
    return out


@pytest.mark.parametrize("rearm", [0.0, 2.0])
def test_onsets_match_brute_force(rearm):
    arena = builtin_arena("d1")
    sw = Swarm(arena, 30, seed=7)
    params = dataclasses.replace(ENCOUNTER, rearm=rearm)
    det = EncounterDetector(sw.n, params)
    frames, times, got = [], [], []
    for k in range(600):
        if k:
            sw.step()
        frames.append(sw.pos.copy())
        times.append(sw.t)
        for i, j in det.update(sw.t, sw.pos):
            got.append((sw.t, int(i), int(j)))
    ref = brute_force_onsets(np.array(frames), times, params.threshold, rearm)
    assert len(ref) > 20
    assert got == ref


def test_continuous_contact_is_one_event_and_initial_contacts_are_not_onsets():
    det = EncounterDetector(3)
    pos = np.array([[0.0, 0.0], [10.0, 0.0], [500.0, 0.0]])
    assert det.update(0.0, pos).size == 0  # already touching at start
    for k in range(1, 5):
        assert det.update(0.1 * k, pos).size == 0
    pos[2] = [20.0, 0.0]  # agent 2 arrives: within 25 mm of both 0 and 1
    ev = det.update(0.5, pos)
    assert ev.tolist() == [[0, 2], [1, 2]]
    assert det.update(0.6, pos).size == 0
    pos[2] = [500.0, 0.0]
    det.update(0.7, pos)
    pos[2] = [20.0, 0.0]
    assert det.update(0.8, pos).tolist() == [[0, 2], [1, 2]]


def test_tags_by_observer_makes_every_encounter_two_sided():
    import numpy as np

    from swarm_topo_ros.sim.encounters import tags_by_observer

    assert tags_by_observer(np.array([[0, 3], [1, 3], [0, 2]])) == {0: [3, 2], 3: [0, 1], 1: [3], 2: [0]}
    assert tags_by_observer(np.zeros((0, 2), dtype=np.int64)) == {}
