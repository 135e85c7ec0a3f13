"""Ground-truth frames (sim time, every agent's position) kept in memory or appended to a file (pure numpy).

The launcher's run monitor receives the emulator's positions every
``EXPLORED.sample_period`` s of sim time for the explored-region truth of the
summary.  Kept in memory they grow without bound with the run (250 agents:
4 KB per sample); :class:`FramesLog` with a ``path`` appends each frame to a
raw float64 file instead and reads them back when the run is over.  A record
is ``1 + 2 N`` float64: the sim time (s), then ``x0, y0, x1, y1, ...`` (mm).
Frames are returned in time order with one frame per time (a frame received
twice, the newer copy kept).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["FramesLog"]


class FramesLog:
    """Frames in time order, in memory (``path`` None) or in a file (see the module docstring).

    Args:
        path: the file to append to (created or truncated now); None = in memory.
    """

    def __init__(self, path: str | Path | None = None) -> None:
        self.path = None if path is None else Path(path)
        self._mem: dict[float, np.ndarray] = {}
        self._n_agents: int | None = None
        self.n_frames = 0
        if self.path is not None:
            self.path.write_bytes(b"")

    def add(self, t: float, xy: np.ndarray) -> None:
        """One frame: sim time ``t`` s, positions ``xy`` of shape (N, 2), mm.  A frame with another N than
        the first is refused (``ValueError``)."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        if self._n_agents is None:
            self._n_agents = len(xy)
        elif len(xy) != self._n_agents:
            raise ValueError(f"a frame of {len(xy)} agents after frames of {self._n_agents}")
        self.n_frames += 1
        if self.path is None:
            self._mem[float(t)] = xy.copy()
            return
        with open(self.path, "ab") as f:
            f.write(np.concatenate([[float(t)], xy.ravel()]).tobytes())

    def frames(self, n_agents: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """(T,) sim times s and (T, N, 2) positions mm, in time order (``n_agents``: N of an empty result)."""
        if self._n_agents is None:
            return np.zeros(0), np.zeros((0, n_agents, 2))
        n = self._n_agents
        if self.path is None:
            ts = sorted(self._mem)
            return np.asarray(ts), np.stack([self._mem[t] for t in ts])
        rec = np.fromfile(self.path, dtype=np.float64).reshape(-1, 1 + 2 * n)
        times = rec[:, 0]
        # time order, one frame per time: the last copy received of each
        order = np.lexsort((np.arange(len(times)), times))
        last = np.r_[times[order][1:] != times[order][:-1], True]
        keep = order[last]
        return times[keep].copy(), rec[keep, 1:].reshape(-1, n, 2)
