"""The pure drawing of the animated run, driven with arrays (no bag, no ROS)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from PIL import Image

from swarm_topo_ros.defaults import Phase
from swarm_topo_ros.sim.arena import load_arena
from swarm_topo_ros.viz import animation
from swarm_topo_ros.viz.animation import AnimationError, BarcodeSample, RunFrames, check_writer, positions_at

N_AGENTS = 15


def frames_data(n_barcodes: int = 5) -> RunFrames:
    """d2, agents circling its hole at 180 mm, a barcode every 10 s (b1 0 then 1, every other one undetermined)."""
    times = np.arange(0.0, 10.0 * n_barcodes + 0.5, 1.0)
    a = np.linspace(0, 2 * np.pi, N_AGENTS, endpoint=False)[None, :] + 0.1 * times[:, None]
    pos = np.stack([180 * np.cos(a), 180 * np.sin(a)], axis=-1)
    bars = np.array([[0, 0.0, math.inf], [0, 0.0, 0.4], [1, 1.0, 6.0], [1, 2.0, 2.3]])
    bcs = [BarcodeSample(t=10.0 * (k + 1), betti=(1, int(k >= 2)), verdict="confident" if k % 2 else "undetermined",
                         confidence=0.7 if k % 2 else 0.2, phase="I" if k < 2 else "II", motion="NM" if k < 2 else "WF",
                         bars=bars[: 2 + k % 3], persistence_threshold=2.0, filtration_end=8.0,
                         window=(max(0.0, 10.0 * k - 20), 10.0 * (k + 1)))
           for k in range(n_barcodes)]
    phases = [Phase("I", "NM", 0.0, 20.0), Phase("II", "WF", 20.0, 10.0 * n_barcodes)]
    return RunFrames(arena=load_arena("d2"), barcodes=bcs, times=times, positions=pos, phases=phases,
                     title="test run: positions from arrays")


def gif_frames(path) -> list[np.ndarray]:
    im = Image.open(path)
    out = []
    for k in range(im.n_frames):
        im.seek(k)
        out.append(np.asarray(im.convert("RGB"), dtype=np.int16))
    return out


def test_gif_has_one_frame_per_barcode_and_each_frame_is_new(tmp_path):
    data = frames_data(4)
    out = tmp_path / "sub" / "run.gif"
    assert animation.write_animation(data, out, fps=5, dpi=40) == 4
    im = Image.open(out)
    assert im.format == "GIF" and im.n_frames == 4
    assert im.size == (round(11.0 * 40), round(5.6 * 40))
    frames = gif_frames(out)
    w = frames[0].shape[1]
    for a, b in zip(frames, frames[1:]):
        # the arena panel (agents moved) and the Betti / barcode panels (one more barcode) both change
        assert np.abs(a[:, : w // 2] - b[:, : w // 2]).sum() > 0
        assert np.abs(a[:, w // 2:] - b[:, w // 2:]).sum() > 0


def test_frame_shows_the_agents_at_the_barcode_time_and_the_betti_numbers_so_far():
    data = frames_data(4)
    anim = animation.RunAnimator(data)
    try:
        anim.draw(2)
        shown = anim.drawn()
        assert np.allclose(shown["agents"], positions_at(data.times, data.positions, 30.0))
        t, b1 = shown["steps"][1]
        assert list(t) == [10.0, 20.0, 30.0] and list(b1) == [0, 0, 1]
        # undetermined barcodes (k = 0, 2) hollow, confident (k = 1) filled
        assert shown["undetermined"][0].tolist() == [[10.0, 1.0], [30.0, 1.0]]
        assert shown["confident"][0].tolist() == [[20.0, 1.0]]
        assert "t = 30.0 s, phase II (WF)" in anim.ax_arena.get_title()
        assert "(b0, b1) = (1, 1), undetermined 0.20" in anim.ax_betti.get_title()
        # barcode k = 2 has 4 bars: H0 one infinite + one short, H1 one persistent + one short
        assert shown["bars"][0] == (2, 1) and shown["bars"][1][0] == 2
        assert "b1 = 1" in anim.ax_h1.get_title()
    finally:
        anim.close()


def test_positions_at_takes_the_last_sample_at_or_before():
    times = np.array([0.0, 1.0, 2.0])
    pos = np.arange(3 * 2 * 2, dtype=float).reshape(3, 2, 2)
    assert np.array_equal(positions_at(times, pos, 1.0), pos[1])
    assert np.array_equal(positions_at(times, pos, 1.7), pos[1])
    assert np.array_equal(positions_at(times, pos, 9.0), pos[2])
    assert np.array_equal(positions_at(times, pos, -1.0), pos[0])


def test_formats_unknown_suffix_and_missing_ffmpeg(monkeypatch, tmp_path):
    from matplotlib.animation import FFMpegWriter

    assert check_writer(tmp_path / "a.GIF") == "pillow"
    with pytest.raises(AnimationError, match=r"unknown format '\.avi'.*\.gif"):
        check_writer(tmp_path / "a.avi")
    monkeypatch.setattr(FFMpegWriter, "isAvailable", classmethod(lambda cls: False))
    with pytest.raises(AnimationError, match=r"ffmpeg.*not installed.*write a \.gif instead"):
        check_writer(tmp_path / "a.mp4")
    with pytest.raises(AnimationError):
        animation.write_animation(frames_data(2), tmp_path / "a.mp4")
    assert not (tmp_path / "a.mp4").exists()


@pytest.mark.skipif(not __import__("matplotlib.animation").animation.FFMpegWriter.isAvailable(),
                    reason="ffmpeg is not installed")
def test_mp4_with_ffmpeg(tmp_path):
    out = tmp_path / "run.mp4"
    assert animation.write_animation(frames_data(3), out, dpi=40) == 3
    assert out.stat().st_size > 0


def test_inconsistent_input_is_refused():
    d = frames_data(2)
    with pytest.raises(ValueError, match="positions must be"):
        RunFrames(arena=d.arena, barcodes=d.barcodes, times=d.times[:-1], positions=d.positions)
    with pytest.raises(ValueError, match="no barcode"):
        RunFrames(arena=d.arena, barcodes=[], times=d.times, positions=d.positions)
    with pytest.raises(ValueError, match="sorted"):
        RunFrames(arena=d.arena, barcodes=d.barcodes[::-1], times=d.times, positions=d.positions)
