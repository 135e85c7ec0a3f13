"""Figure of the swarm's trajectories and encounter points (like paper Fig. 7a)."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from swarm_topo_ros.sim.arena import Arena


def draw_arena(ax, arena: Arena) -> None:
    """Outline every boundary ring of ``arena`` on ``ax`` (mm)."""
    for ring in arena.rings:
        ax.plot(ring[:, 0], ring[:, 1], color="black", lw=1.5)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")


def plot_trajectories(path: str | Path, arena: Arena, times: np.ndarray, frames: np.ndarray,
                      event_xy: np.ndarray | None = None, max_agents: int = 60, title: str = "") -> None:
    """Save a PNG of trajectories (frames (T, N, 2) mm at ``times`` s) and encounter points (k, 2) mm."""
    fig, ax = plt.subplots(figsize=(8, 6.5), dpi=110)
    draw_arena(ax, arena)
    n = frames.shape[1] if frames.ndim == 3 else 0
    show: np.ndarray | list[int] = np.linspace(0, n - 1, min(n, max_agents)).astype(int) if n else []
    for i in show:
        ax.plot(frames[:, i, 0], frames[:, i, 1], lw=0.5, alpha=0.6)
    if event_xy is not None and len(event_xy):
        ax.scatter(event_xy[:, 0], event_xy[:, 1], s=3, c="red", alpha=0.4, label=f"{len(event_xy)} encounters")
        ax.legend(loc="upper right", fontsize=8)
    if n:
        ax.scatter(frames[-1, :, 0], frames[-1, :, 1], s=6, c="black", zorder=3)
    span = f" t = {times[0]:.0f}-{times[-1]:.0f} s" if len(times) else ""
    ax.set_title((title + span).strip())
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
