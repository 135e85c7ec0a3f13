"""``--ground-truth``: what the launcher passes to the emulator and the recorder, and nothing when it is off."""
from __future__ import annotations

from pathlib import Path

import pytest

from swarm_topo_ros.cli import main
from swarm_topo_ros.launch import runner
from swarm_topo_ros.launch.runner import LaunchOptions, build_children, launch, resolve_scenario


def _commands(tmp_path: Path, **over) -> dict[str, list[str]]:
    opt = LaunchOptions(out=tmp_path / "run", scenario="case1", **over)
    return {c.name: c.cmd for c in build_children(opt, resolve_scenario(opt), tmp_path / "run")}


def _without_pair(cmd: list[str], param: str) -> list[str]:
    """``cmd`` less its ``-p PARAM:=true`` pair (unchanged if it has none)."""
    i = cmd.index(f"{param}:=true")
    assert cmd[i - 1] == "-p"
    return cmd[:i - 1] + cmd[i + 1:]


def test_off_passes_nothing_new_on_sets_the_emulator_and_the_recorder(tmp_path):
    bag = tmp_path / "bag"
    off = _commands(tmp_path, record=bag)
    assert off == _commands(tmp_path, record=bag, ground_truth=False)
    assert not [a for cmd in off.values() for a in cmd if "ground_truth:=" in a]  # only ground_truth_period
    on = _commands(tmp_path, record=bag, ground_truth=True)
    # on: one parameter more for the emulator and the recorder, every other argument the same
    assert _without_pair(on["emulator"], "publish_ground_truth") == off["emulator"]
    assert _without_pair(on["recorder"], "ground_truth") == off["recorder"]
    assert on["base_station"] == off["base_station"] and on["controller"] == off["controller"]
    no_bag = _commands(tmp_path, ground_truth=True)
    assert "publish_ground_truth:=true" in no_bag["emulator"] and "recorder" not in no_bag


def test_cli_flag_reaches_the_launch_options(tmp_path, monkeypatch):
    seen = []

    def fake_launch(opt, log=None):
        seen.append(opt)
        return 2

    monkeypatch.setattr(runner, "launch", fake_launch)
    main(["run", "--scenario", "case1", "--out", str(tmp_path / "a")])
    main(["run", "--scenario", "case1", "--ground-truth", "--out", str(tmp_path / "b")])
    assert [o.ground_truth for o in seen] == [False, True]


def test_a_non_bool_ground_truth_is_refused_before_anything_starts(tmp_path, monkeypatch):
    def refuse(child, _env):
        raise AssertionError(f"the launcher started {child.name}")

    monkeypatch.setattr(runner.Child, "start", refuse)
    lines: list[str] = []
    assert launch(LaunchOptions(out=tmp_path / "run", ground_truth="yes"), log=lines.append) == 2
    assert "--ground-truth" in lines[-1] and not (tmp_path / "run").exists()


def test_help_names_the_topics(capsys):
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    out = capsys.readouterr().out
    assert "--ground-truth" in out and "/ground_truth/markers" in out and "/ground_truth/arena" in out
