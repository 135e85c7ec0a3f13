"""``swarm-topo animate``: a GIF from a small run bag; bad options and inputs exit 2 naming them, nothing written."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from anim_bags import write_run_bag, write_summary
from PIL import Image

from swarm_topo_ros.cli import main


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory) -> Path:
    run = tmp_path_factory.mktemp("animate") / "run"
    write_run_bag(run / "bag", t_end=40.0)
    write_summary(run, sim_time_s=40.0)
    return run


def test_animate_writes_one_gif_frame_per_barcode(run_dir, tmp_path, capsys):
    out = tmp_path / "a" / "run.gif"
    assert main(["animate", str(run_dir), "--out", str(out), "--dpi", "40"]) == 0
    im = Image.open(out)
    assert im.n_frames == 4  # barcodes at 10, 20, 30, 40 s
    first = im.convert("RGB").tobytes()
    im.seek(3)
    assert im.convert("RGB").tobytes() != first
    assert "4 frames (barcodes at 10 .. 40 s), positions recorded" in capsys.readouterr().out


# (extra options, file name of --out (None: an existing directory), the option the message names)
BAD = [
    (["--fps", "0"], "run.gif", "--fps"),
    (["--fps", "nan"], "run.gif", "--fps"),
    (["--dpi", "0"], "run.gif", "--dpi"),
    (["--dpi", "5000"], "run.gif", "--dpi"),
    ([], "run.avi", "--out"),
    ([], None, "--out"),
]


@pytest.mark.parametrize("extra,name,option", BAD, ids=[" ".join(a) + f" {n}" for a, n, _ in BAD])
def test_bad_option_exits_2_naming_it(extra, name, option, run_dir, tmp_path, capsys):
    out = tmp_path / "o" / name if name else tmp_path
    with pytest.raises(SystemExit) as exc:
        main(["animate", str(run_dir), "--out", str(out), *extra])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("usage: swarm-topo animate")
    assert f"swarm-topo animate: error: argument {option}" in err and "Traceback" not in err
    assert not (tmp_path / "o").exists()


def test_mp4_without_ffmpeg_exits_2_suggesting_gif(monkeypatch, run_dir, tmp_path, capsys):
    from matplotlib.animation import FFMpegWriter

    monkeypatch.setattr(FFMpegWriter, "isAvailable", classmethod(lambda cls: False))
    with pytest.raises(SystemExit) as exc:
        main(["animate", str(run_dir), "--out", str(tmp_path / "o" / "run.mp4")])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "argument --out:" in err and "ffmpeg" in err and "write a .gif instead" in err
    assert not (tmp_path / "o").exists()


def test_bad_paths_exit_2_with_one_message(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["animate", str(tmp_path / "missing"), "--out", str(tmp_path / "r.gif")])
    assert exc.value.code == 2
    assert f"argument RUN: no such run directory or bag: {tmp_path / 'missing'}" in capsys.readouterr().err
    write_summary(tmp_path / "nobag")
    with pytest.raises(SystemExit) as exc:
        main(["animate", str(tmp_path / "nobag"), "--out", str(tmp_path / "r.gif")])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"swarm-topo: {tmp_path / 'nobag'}: no bag in the run directory")
    assert not (tmp_path / "r.gif").exists()


def test_from_the_shell_no_traceback(tmp_path):
    r = subprocess.run([sys.executable, "-m", "swarm_topo_ros.cli", "animate", str(tmp_path), "--out",
                        str(tmp_path / "r.gif")], capture_output=True, text=True, timeout=60,
                       env={**os.environ, "ROS_LOG_DIR": str(tmp_path)})
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert r.stderr.strip() == f"swarm-topo: {tmp_path}: not a run directory (no summary.json) nor a bag (no " \
                               "metadata.yaml or .mcap file)"
