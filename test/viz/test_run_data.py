"""Reading a run for the animation: ground-truth bags, re-simulation checked against the bag's tags, bad inputs."""
from __future__ import annotations

import numpy as np
import pytest
from anim_bags import write_run_bag, write_summary

from swarm_topo_ros.defaults import Phase
from swarm_topo_ros.sim.arena import load_arena
from swarm_topo_ros.sim.run import simulate
from swarm_topo_ros.viz.run_data import RunDataError, find_run, load_run

PHASES = [Phase("I", "NM", 0.0, 30.0), Phase("II", "WF", 30.0, 60.0)]


def test_ground_truth_bag_in_a_run_directory(tmp_path):
    run = tmp_path / "run"
    info = write_run_bag(run / "bag")
    write_summary(run, parameters={"dt_s": 0.1, "record": str(tmp_path / "elsewhere" / "bag"), "extra": {}})
    frames, report = load_run(run)  # parameters.record is stale: found by its name inside the run directory
    assert report["positions"] == "recorded" and report["bag"] == str(run / "bag")
    assert "positions recorded (/ground_truth/poses)" in frames.title
    # poses in m in the bag -> mm, at the recorded sim times
    assert np.allclose(frames.times, info["times"])
    assert np.allclose(frames.positions, info["positions"], atol=1e-9)
    # the arena from /ground_truth/arena (a GeoJSON Feature, as the emulator publishes it; d2: one hole)
    assert frames.arena.name == "d2" and frames.arena.source.endswith(":/ground_truth/arena")
    assert frames.arena.truth_interior() == (1, 1)
    assert abs(frames.arena.geometry.area - load_arena("d2").geometry.area) < 1e-6
    # one frame per barcode time; at a phase end the phase-end barcode is shown
    assert [b.t for b in frames.barcodes] == info["barcode_times"] == [10.0, 20.0, 30.0, 40.0, 50.0, 60.0]
    by_t = {b.t: b for b in frames.barcodes}
    assert by_t[30.0].betti == (1, 1) and by_t[30.0].verdict == "confident"
    assert by_t[20.0].betti == (1, 1) and by_t[20.0].verdict == "undetermined"
    assert by_t[10.0].bars.shape == (8, 3) and np.isinf(by_t[10.0].bars[0, 2])
    assert [(p.name, p.motion, p.t_start, p.t_end) for p in frames.phases] == [("I", "NM", 0.0, 30.0),
                                                                              ("II", "WF", 30.0, 60.0)]


def test_bag_alone_takes_its_phases_from_the_controller_topic(tmp_path):
    write_run_bag(tmp_path / "b")
    assert find_run(tmp_path / "b")[1] is None
    frames, report = load_run(tmp_path / "b" / "b.mcap")
    assert report["summary"] is None and report["positions"] == "recorded"
    assert [p.name for p in frames.phases] == ["I", "II"]


def _tags(events):
    return [x for t, a, b in zip(events.t.tolist(), events.a.tolist(), events.b.tolist())
            for x in ((t, a, b), (t, b, a))]


@pytest.fixture(scope="module")
def sim_run():
    """The run the summary describes, simulated by the core (what the emulator computes for its seed)."""
    return simulate(load_arena("d1"), 12, 60.0, phases=PHASES, seed=3, record_every=1.0)


def test_resimulation_reproduces_the_recorded_tags(tmp_path, sim_run):
    assert len(sim_run.events) > 20
    run = tmp_path / "run"
    write_run_bag(run / "bag", arena="d1", ground_truth=False, arena_topic=False, tags=_tags(sim_run.events))
    write_summary(run, arena="d1")
    frames, report = load_run(run)
    assert report["positions"] == "re-simulated" and report["reproduced"] is True
    assert f"reproduces the run's {len(sim_run.events)} recorded encounter events exactly" in frames.title
    assert frames.arena.name == "d1"
    assert np.allclose(frames.times, sim_run.times) and np.allclose(frames.positions, sim_run.frames)


def test_resimulation_that_differs_says_not_recorded(tmp_path, sim_run):
    tags = _tags(sim_run.events)[:-2]  # the last event lost
    run = tmp_path / "run"
    write_run_bag(run / "bag", arena="d1", ground_truth=False, arena_topic=False, tags=tags)
    write_summary(run, arena="d1")
    frames, report = load_run(run)
    assert report["reproduced"] is False
    assert "positions re-simulated, not recorded: they differ from the run" in frames.title
    n = len(sim_run.events)
    assert f"gives {n} encounter events, the bag {n - 1}, {n - 1} in common" in frames.title


def test_simulate_replaces_recorded_poses_and_without_tags_is_unchecked(tmp_path):
    run = tmp_path / "run"
    write_run_bag(run / "bag")
    write_summary(run)
    frames, report = load_run(run, simulate=True, arena="d2")
    assert report["positions"] == "re-simulated" and report["reproduced"] is None
    assert "positions re-simulated, not recorded" in frames.title and frames.positions.shape[1] == 12
    assert frames.times[-1] >= 60.0 - 1e-9


def test_inputs_that_cannot_be_animated(tmp_path):
    with pytest.raises(RunDataError, match="no such run directory or bag"):
        load_run(tmp_path / "missing")
    (tmp_path / "empty").mkdir()
    with pytest.raises(RunDataError, match="not a run directory .no summary.json. nor a bag"):
        load_run(tmp_path / "empty")
    write_summary(tmp_path / "nobag")
    with pytest.raises(RunDataError, match="no bag in the run directory.*--record"):
        load_run(tmp_path / "nobag")
    write_run_bag(tmp_path / "plain" / "b", ground_truth=False)
    with pytest.raises(RunDataError, match="no /ground_truth/poses in the bag and no summary.json"):
        load_run(tmp_path / "plain" / "b")
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "summary.json").write_text("{not json")
    with pytest.raises(RunDataError, match="not a readable summary.json"):
        load_run(tmp_path / "bad")
