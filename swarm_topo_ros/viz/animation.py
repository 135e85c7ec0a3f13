"""The animated run: the swarm in its arena beside the live Betti numbers and the current barcode (pure, no rclpy).

One frame per barcode (the sim times of the base station's ``/barcodes``
messages, one period apart, plus the phase ends):

- left: the arena (its walls and holes, mm) and every agent at the frame's
  sim time (the last position sample at or before it);
- top right: b0 and b1 of every barcode up to the frame, as a step plot over
  sim time (s), filled markers for ``confident`` barcodes, hollow ones for
  ``undetermined``; the controller phases are shaded and named;
- below: the H0 and H1 bars of the frame's barcode (filtration value, s; red
  when at least the persistence threshold long or infinite, as
  :func:`swarm_topo_ros.topology.plots.plot_barcode` colours them; infinite
  bars run to the right edge and end in an arrow head).

:func:`write_animation` writes the frames with matplotlib's animation writers:
``PillowWriter`` for ``.gif``, ``FFMpegWriter`` for ``.mp4`` (which needs the
``ffmpeg`` program; :func:`check_writer` says so before any work).  Agg backend.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import cast

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import matplotlib.ticker
import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.patches import PathPatch
from matplotlib.path import Path as MplPath

from swarm_topo_ros.defaults import Phase
from swarm_topo_ros.sim.arena import Arena
from swarm_topo_ros.timebase import MATCH_TOL

__all__ = ["AnimationError", "BarcodeSample", "RunFrames", "SUFFIXES", "check_writer", "make_writer",
           "positions_at", "RunAnimator", "write_animation"]

#: Output formats: file suffix -> what writes it.
SUFFIXES = {".gif": "pillow", ".mp4": "ffmpeg"}
#: Colours of b0 and b1.
DIM_COLORS = ("tab:blue", "tab:orange")
CONFIDENT = "confident"
#: Colour of a persistent bar (as topology.plots.plot_barcode draws it).
PERSISTENT_COLOR = "tab:red"


class AnimationError(ValueError):
    """The animation cannot be written (unknown format, ffmpeg missing); the message says what to do."""


@dataclass(frozen=True)
class BarcodeSample:
    """One barcode of the run, as the animation draws it.

    Attributes:
        t: sim time at which the base station computed it, s (the message's stamp).
        betti: (b0, b1).
        verdict: ``confident``, ``undetermined`` or "" (unknown).
        confidence: in [0, 1].
        phase, motion: the controller phase and its motion (NM / WF / RW) when computed ("" if none).
        bars: (k, 3) float array of (dimension, birth s, death s; inf = never dies).
        persistence_threshold: bars at least this long are persistent, s.
        filtration_end: largest finite filtration value, s.
        window: (start, end) of the events used, s.
    """

    t: float
    betti: tuple[int, int]
    verdict: str = ""
    confidence: float = math.nan
    phase: str = ""
    motion: str = ""
    bars: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    persistence_threshold: float = 0.0
    filtration_end: float = 0.0
    window: tuple[float, float] = (math.nan, math.nan)

    def intervals(self, dim: int) -> np.ndarray:
        """(m, 2) (birth, death) of dimension ``dim``, s, longest first."""
        b = np.asarray(self.bars, dtype=float).reshape(-1, 3)
        iv = b[b[:, 0] == dim, 1:]
        if not iv.size:
            return iv.reshape(0, 2)
        length = np.where(np.isfinite(iv[:, 1]), iv[:, 1] - iv[:, 0], np.inf)
        return iv[np.argsort(-length, kind="stable")]


@dataclass
class RunFrames:
    """Everything the animation draws.

    Attributes:
        arena: walls and holes, mm.
        barcodes: one per frame, sorted by ``t`` (s), distinct times.
        times: (T,) sim times of the position samples, s, increasing.
        positions: (T, N, 2) agent positions at those times, mm.
        phases: the controller phases (name, motion, t_start, t_end s) to shade; may be empty.
        title: the figure's title (what the run is, where the positions come from).
    """

    arena: Arena
    barcodes: list[BarcodeSample]
    times: np.ndarray
    positions: np.ndarray
    phases: Sequence[Phase] = ()
    title: str = ""

    def __post_init__(self) -> None:
        self.times = np.asarray(self.times, dtype=float).reshape(-1)
        self.positions = np.asarray(self.positions, dtype=float)
        if self.positions.ndim != 3 or self.positions.shape[-1] != 2 or len(self.positions) != len(self.times):
            raise ValueError(f"positions must be (T, N, 2) with T = {len(self.times)} sample times, got shape "
                             f"{self.positions.shape}")
        if not self.barcodes:
            raise ValueError("no barcode: nothing to animate (one frame per barcode)")
        ts = [b.t for b in self.barcodes]
        if any(b <= a for a, b in zip(ts, ts[1:])):
            raise ValueError("barcodes must be sorted by time, one per time")

    @property
    def t_end(self) -> float:
        """Right end of the time axis, s: the last barcode or phase end, whichever is later."""
        ends = [self.barcodes[-1].t] + [p.t_end for p in self.phases if math.isfinite(p.t_end)]
        return max(max(ends), 1e-9)


def positions_at(times: np.ndarray, positions: np.ndarray, t: float) -> np.ndarray:
    """(N, 2) positions (mm) of the last sample at or before ``t`` (s); the first sample before any."""
    if not len(times):
        return np.zeros((0, 2))
    k = int(np.searchsorted(times, t + MATCH_TOL, side="right")) - 1
    return positions[max(k, 0)]


def check_writer(path: str | Path) -> str:
    """The writer a path needs (``pillow`` / ``ffmpeg``), or :class:`AnimationError` saying why it cannot be written."""
    suffix = Path(path).suffix.lower()
    kind = SUFFIXES.get(suffix)
    if kind is None:
        raise AnimationError(f"{path}: unknown format {suffix or '(no suffix)'!r}: give a .gif (Pillow) or an "
                             ".mp4 (ffmpeg) file")
    if kind == "ffmpeg":
        from matplotlib.animation import FFMpegWriter

        if not FFMpegWriter.isAvailable():
            raise AnimationError(f"{path}: an .mp4 needs the ffmpeg program (matplotlib's FFMpegWriter runs "
                                 f"'{matplotlib.rcParams['animation.ffmpeg_path']}'), which is not installed "
                                 "or not on PATH; write a .gif instead (Pillow, no extra program)")
    return kind


def make_writer(path: str | Path, fps: float):
    """The matplotlib movie writer for ``path``: ``PillowWriter`` (.gif) or ``FFMpegWriter`` (.mp4)."""
    from matplotlib.animation import FFMpegWriter, PillowWriter

    if check_writer(path) == "pillow":
        return PillowWriter(fps=cast(int, fps))  # a float works; the stubs say int
    return FFMpegWriter(fps=cast(int, fps))


def _arena_patch(arena: Arena) -> PathPatch:
    """The arena's floor as one filled patch (holes left open), mm."""
    verts, codes = [], []
    for ring in arena.rings:
        ring = np.asarray(ring, dtype=float)
        verts.append(ring)
        codes += [MplPath.MOVETO] + [MplPath.LINETO] * (len(ring) - 2) + [MplPath.CLOSEPOLY]
    return PathPatch(MplPath(np.concatenate(verts), codes), facecolor="0.94", edgecolor="none", zorder=0)


class RunAnimator:
    """The figure of a run; :meth:`draw` shows frame ``k`` (the ``k``-th barcode).

    Args:
        data: what to draw.
        figsize: inches (width, height).
    """

    def __init__(self, data: RunFrames, figsize: tuple[float, float] = (11.0, 5.6)) -> None:
        self.data = data
        self.fig = plt.figure(figsize=figsize)
        gs = self.fig.add_gridspec(3, 2, width_ratios=(1.05, 1.0), height_ratios=(1.15, 1.0, 0.75),
                                   left=0.06, right=0.98, bottom=0.10, top=0.88, wspace=0.18, hspace=0.75)
        self.ax_arena = self.fig.add_subplot(gs[:, 0])
        self.ax_betti = self.fig.add_subplot(gs[0, 1])
        self.ax_h0 = self.fig.add_subplot(gs[1, 1])
        self.ax_h1 = self.fig.add_subplot(gs[2, 1])
        self._setup_arena()
        self._setup_betti()
        self._bars = [self._setup_bars(ax) for ax in (self.ax_h0, self.ax_h1)]
        if data.title:
            self.fig.suptitle(data.title, fontsize=9)

    # ----------------------------------------------------------------- set-up
    def _setup_arena(self) -> None:
        ax, arena = self.ax_arena, self.data.arena
        ax.add_patch(_arena_patch(arena))
        for ring in arena.rings:
            ax.plot(ring[:, 0], ring[:, 1], color="black", lw=1.4, zorder=1)
        x0, y0, x1, y1 = arena.bounds
        pad = 0.03 * max(x1 - x0, y1 - y0)
        ax.set_xlim(x0 - pad, x1 + pad)
        ax.set_ylim(y0 - pad, y1 + pad)
        ax.set_aspect("equal")
        ax.set_xlabel("x (mm)")
        ax.set_ylabel("y (mm)")
        ax.tick_params(labelsize=7)
        n = self.data.positions.shape[1]
        self._agents = ax.scatter(np.zeros(n), np.zeros(n), s=7, c="tab:green", edgecolors="black",
                                  linewidths=0.3, zorder=3)

    def _setup_betti(self) -> None:
        ax, d = self.ax_betti, self.data
        t_end = d.t_end
        for k, ph in enumerate(d.phases):
            t1 = min(ph.t_end, t_end) if math.isfinite(ph.t_end) else t_end
            ax.axvspan(ph.t_start, t1, color="0.90" if k % 2 == 0 else "0.97", zorder=0, lw=0)
            ax.text(0.5 * (ph.t_start + t1), 1.02, f"{ph.name} {ph.motion}", transform=ax.get_xaxis_transform(),
                    ha="center", va="bottom", fontsize=7)
        top = max(max(b.betti) for b in d.barcodes)
        ax.set_xlim(0.0, t_end * 1.01)
        ax.set_ylim(-0.4, 1.25 * top + 1.0)  # room for the legend above the highest value
        ax.yaxis.set_major_locator(matplotlib.ticker.MaxNLocator(integer=True))
        ax.set_xlabel("sim time (s)", fontsize=8)
        ax.set_ylabel("Betti number", fontsize=8)
        ax.tick_params(labelsize=7)
        self._steps, self._filled, self._hollow = [], [], []
        for dim, color in enumerate(DIM_COLORS):
            (line,) = ax.plot([], [], drawstyle="steps-post", color=color, lw=1.5, label=f"b{dim}", zorder=2)
            self._steps.append(line)
            size = 24 if dim == 0 else 12  # b1's marker inside b0's where they are equal
            self._filled.append(ax.scatter([], [], s=size, color=color, zorder=3 + dim))
            self._hollow.append(ax.scatter([], [], s=size, facecolors="white", edgecolors=color, zorder=3 + dim))
        self._hollow_key = ax.scatter([], [], s=16, facecolors="white", edgecolors="0.3", label="undetermined")
        self._cursor = ax.axvline(0.0, color="black", lw=0.8, ls=":", zorder=1)
        ax.legend(loc="upper left", fontsize=7, ncol=3, framealpha=0.8)

    @staticmethod
    def _setup_bars(ax):
        """A LineCollection of bars and the arrow heads of infinite ones, updated in place per frame."""
        lines = LineCollection([], linewidths=2.0, capstyle="butt")
        ax.add_collection(lines)
        heads = ax.scatter([], [], marker=">", s=18, color=PERSISTENT_COLOR, zorder=3)
        ax.set_yticks([])
        ax.set_xlabel("filtration value (s)", fontsize=7)
        ax.tick_params(labelsize=7)
        return lines, heads

    def _draw_bars(self, dim: int, bc: BarcodeSample, x_max: float, title: str) -> None:
        """Bars (birth, death) of dimension ``dim``, longest at the bottom; persistent ones red, inf to ``x_max``."""
        ax = (self.ax_h0, self.ax_h1)[dim]
        lines, heads = self._bars[dim]
        iv = bc.intervals(dim)
        inf = ~np.isfinite(iv[:, 1])
        end = np.where(inf, x_max, iv[:, 1])
        y = np.arange(len(iv), dtype=float)
        lines.set_segments([[(b, k), (e, k)] for b, e, k in zip(iv[:, 0], end, y)])
        persistent = inf | (iv[:, 1] - iv[:, 0] >= bc.persistence_threshold)
        lines.set_colors([PERSISTENT_COLOR if p else "0.55" for p in persistent])
        heads.set_offsets(np.column_stack([end[inf], y[inf]]).reshape(-1, 2))
        ax.set_xlim(0.0, x_max * 1.03)
        ax.set_ylim(-1.0, max(len(iv), 1))
        ax.set_title(title, fontsize=8)

    # ----------------------------------------------------------------- frames
    def draw(self, k: int) -> None:
        """Show frame ``k``: agents at barcode ``k``'s time, Betti numbers up to it, its bars."""
        d = self.data
        bc = d.barcodes[k]
        self._agents.set_offsets(positions_at(d.times, d.positions, bc.t))
        where = f", phase {bc.phase} ({bc.motion})" if bc.phase else (f", {bc.motion}" if bc.motion else "")
        self.ax_arena.set_title(f"t = {bc.t:.1f} s{where}: {d.positions.shape[1]} agents", fontsize=9)

        upto = d.barcodes[:k + 1]
        t = np.array([b.t for b in upto])
        conf = np.array([b.verdict == CONFIDENT for b in upto])
        for dim in (0, 1):
            y = np.array([b.betti[dim] for b in upto], dtype=float)
            # each value holds until the next barcode (steps-post)
            self._steps[dim].set_data(t, y)
            xy = np.column_stack([t, y])
            self._filled[dim].set_offsets(xy[conf].reshape(-1, 2))
            self._hollow[dim].set_offsets(xy[~conf].reshape(-1, 2))
        self._cursor.set_xdata([bc.t, bc.t])
        verdict = f"{bc.verdict} {bc.confidence:.2f}" if bc.verdict else "verdict unknown"
        self.ax_betti.set_title(f"(b0, b1) = ({bc.betti[0]}, {bc.betti[1]}), {verdict}", fontsize=9, pad=12)

        finite = [x for x in (bc.filtration_end, *np.asarray(bc.bars, float).reshape(-1, 3)[:, 2]) if np.isfinite(x)]
        x_max = 1.1 * max(finite) if finite and max(finite) > 0 else 1.0
        win = "" if not all(np.isfinite(bc.window)) else f", window [{bc.window[0]:g}, {bc.window[1]:g}] s"
        for dim in (0, 1):
            self._draw_bars(dim, bc, x_max, f"H{dim} bars: b{dim} = {bc.betti[dim]}" + (win if dim == 0 else ""))

    def drawn(self) -> dict:
        """What the current frame shows, as data: ``agents`` (N, 2) positions mm; per Betti number
        ``steps`` (times s, values), ``confident`` and ``undetermined`` (K, 2) markers (time s, value);
        ``bars``: per dimension (bar segments, infinite-bar heads)."""
        return {"agents": np.asarray(self._agents.get_offsets()),
                "steps": [tuple(np.asarray(v) for v in line.get_data()) for line in self._steps],
                "confident": [np.asarray(s.get_offsets()) for s in self._filled],
                "undetermined": [np.asarray(s.get_offsets()) for s in self._hollow],
                "bars": [(len(lines.get_segments()), len(heads.get_offsets())) for lines, heads in self._bars]}

    def close(self) -> None:
        plt.close(self.fig)


def write_animation(data: RunFrames, path: str | Path, *, fps: float = 4.0, dpi: float = 80.0,
                    figsize: tuple[float, float] = (11.0, 5.6)) -> int:
    """Write one frame per barcode of ``data`` to ``path`` (.gif or .mp4); returns the number of frames.

    ``fps``: frames per second of the file; ``dpi``: pixels per inch of ``figsize`` (inches).
    Raises :class:`AnimationError` before drawing anything if the format cannot be written.
    """
    path = Path(path)
    writer = make_writer(path, fps)
    path.parent.mkdir(parents=True, exist_ok=True)
    anim = RunAnimator(data, figsize)
    try:
        with writer.saving(anim.fig, str(path), dpi):
            for k in range(len(data.barcodes)):
                anim.draw(k)
                writer.grab_frame()
    finally:
        anim.close()
    return len(data.barcodes)
