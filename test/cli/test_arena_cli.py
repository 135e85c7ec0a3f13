"""``swarm-topo arena generate``: the file it writes is an arena the other commands accept; bad options exit 2."""
import json
import subprocess
import sys

import pytest

from swarm_topo_ros.cli import main
from swarm_topo_ros.defaults import ARENA_GENERATOR as GEN
from swarm_topo_ros.sim.arena import load_arena_file


def test_generate_writes_an_arena_that_estimate_accepts(tmp_path, capsys):
    path = tmp_path / "new" / "dir" / "room.geojson"
    assert main(["arena", "generate", "--seed", "12", "--holes", "1", "--regions", "2", "--out", str(path)]) == 0
    line = capsys.readouterr().out.strip()
    assert line.startswith("gen-12:") and "1 hole" in line and "2 regions" in line and str(path) in line
    assert len(line.splitlines()) == 1
    arena = load_arena_file(path)
    assert arena.truth_interior() == (1, 1) and len(arena.truth_map()["regions"]) == 2
    out = tmp_path / "est"
    assert main(["estimate", "--arena", str(path), "--duration", "5", "--agents", "20", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["truth"] == [1, 1]


def test_same_options_same_file(tmp_path, capsys):
    a, b = tmp_path / "a.geojson", tmp_path / "b.geojson"
    for p in (a, b):
        assert main(["arena", "generate", "--seed", "3", "--size", "900", "--out", str(p)]) == 0
    assert a.read_text() == b.read_text()
    assert json.loads(a.read_text())["properties"]["size_mm"] == pytest.approx(900.0)


@pytest.mark.parametrize("bad", [
    ["--seed", "-1"], ["--seed", "x"], ["--holes", "-1"], ["--holes", str(GEN.max_holes + 1)],
    ["--regions", "0"], ["--regions", str(GEN.max_regions + 1)], ["--size", "nan"], ["--size", "-5"],
    ["--size", "inf"],
])
def test_bad_options_exit_2_with_one_argparse_error(bad, tmp_path, capsys):
    seed = [] if bad[0] == "--seed" else ["--seed", "1"]
    with pytest.raises(SystemExit) as err:
        main(["arena", "generate", *seed, "--out", str(tmp_path / "a.geojson"), *bad])
    assert err.value.code == 2
    stderr = capsys.readouterr().err
    assert "error: argument " + bad[0] in stderr and "Traceback" not in stderr
    assert not (tmp_path / "a.geojson").exists()


def test_impossible_options_exit_2_with_the_cause_and_no_traceback(tmp_path):
    out = tmp_path / "a.geojson"
    proc = subprocess.run([sys.executable, "-m", "swarm_topo_ros.cli", "arena", "generate", "--seed", "1",
                           "--holes", "3", "--size", f"{GEN.size_min:g}", "--out", str(out)],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("swarm-topo: arena generator: ") and "do not fit" in lines[0]
    assert not out.exists()


def test_size_outside_the_generator_range_exits_2(tmp_path, capsys):
    assert main(["arena", "generate", "--seed", "1", "--size", str(GEN.size_max * 2),
                 "--out", str(tmp_path / "a.geojson")]) == 2
    assert "swarm-topo: arena generator: " in capsys.readouterr().err


def test_help_explains_every_option_with_units(capsys):
    with pytest.raises(SystemExit) as err:
        main(["arena", "generate", "--help"])
    assert err.value.code == 0
    text = capsys.readouterr().out
    for opt in ("--seed", "--holes", "--regions", "--size", "--out"):
        assert opt in text
    assert "mm" in text and "GeoJSON" in text


def test_min_hole_makes_every_hole_at_least_that_wide_and_is_in_the_source(tmp_path, capsys):
    from swarm_topo_ros.sim.explored import arena_unambiguous, hole_diameters

    path = tmp_path / "big_holes.geojson"
    assert main(["arena", "generate", "--seed", "5000", "--holes", "3", "--regions", "3", "--min-hole", "250",
                 "--out", str(path)]) == 0
    arena = load_arena_file(path)
    assert arena.truth_interior() == (1, 3)
    assert len(hole_diameters(arena)) == 3 and min(hole_diameters(arena)) >= 250.0 - 1e-6
    assert arena_unambiguous(arena)
    assert "min_hole=250" in json.loads(path.read_text())["properties"]["source"]
    # the default smallest hole keeps the source of before (no min_hole), the same arena as always
    assert main(["arena", "generate", "--seed", "3", "--size", "900", "--out", str(tmp_path / "d.geojson")]) == 0
    assert "min_hole" not in json.loads((tmp_path / "d.geojson").read_text())["properties"]["source"]


@pytest.mark.parametrize("bad", ["50", "nan", "inf", "x", "1601"])
def test_min_hole_outside_its_range_exits_2(bad, tmp_path, capsys):
    with pytest.raises(SystemExit) as err:
        main(["arena", "generate", "--seed", "1", "--min-hole", bad, "--out", str(tmp_path / "a.geojson")])
    assert err.value.code == 2 and "argument --min-hole: must be a number of mm in 100..1600" in capsys.readouterr().err
