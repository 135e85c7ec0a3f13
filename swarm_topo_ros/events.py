"""Encounter events: the only data that crosses from the swarm to the mapper.

An encounter event is ``v = [t, I1, I2]`` (paper eq. 1): a time in seconds and
the ids of the two agents that met.  :class:`Events` holds n of them as three
parallel arrays, always with ``a < b`` for each event (an event is unordered).
"""
from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

CSV_HEADER = ("t", "observer", "observed")


@dataclass(frozen=True)
class Events:
    """n encounter events.

    Attributes:
        t: (n,) float64, event times, s.
        a: (n,) int64, the smaller agent id of each event.
        b: (n,) int64, the larger agent id of each event.
    """

    t: np.ndarray
    a: np.ndarray
    b: np.ndarray

    @classmethod
    def from_arrays(cls, t, i, j) -> Events:
        """Events from times and agent-id pairs in any order (pairs are sorted so a < b)."""
        t = np.asarray(t, dtype=np.float64).reshape(-1)
        i = np.asarray(i, dtype=np.int64).reshape(-1)
        j = np.asarray(j, dtype=np.int64).reshape(-1)
        if not (t.shape == i.shape == j.shape):
            raise ValueError(f"t, i, j must have one length, got {t.shape}, {i.shape}, {j.shape}")
        if np.any(i == j):
            raise ValueError("an encounter needs two different agents (observer == observed)")
        if not np.all(np.isfinite(t)):
            raise ValueError("event times must be finite")
        return cls(t=t, a=np.minimum(i, j), b=np.maximum(i, j))

    @classmethod
    def empty(cls) -> Events:
        return cls.from_arrays(np.zeros(0), np.zeros(0), np.zeros(0))

    def __len__(self) -> int:
        return int(self.t.shape[0])

    @property
    def n_agents_seen(self) -> int:
        """Number of distinct agents that appear in the events."""
        return int(np.unique(np.concatenate([self.a, self.b])).size)

    def take(self, index) -> Events:
        """The events at ``index`` (an integer array or a boolean mask)."""
        return Events(t=self.t[index], a=self.a[index], b=self.b[index])

    def in_window(self, t_start: float, t_end: float) -> Events:
        """Events with ``t_start <= t <= t_end`` (s)."""
        return self.take((self.t >= t_start) & (self.t <= t_end))

    def canonical(self) -> Events:
        """Sorted by (t, a, b) with exact duplicates removed.

        A stream with repeated or out-of-order tags (e.g. both agents of an
        encounter reporting it, or a merged recording) gives the same
        canonical events as the clean stream.
        """
        if len(self) == 0:
            return self
        rec = np.rec.fromarrays([self.t, self.a, self.b], formats=[self.t.dtype, self.a.dtype, self.b.dtype],
                                names="t,a,b")
        uniq = np.unique(rec)  # sorts by t, then a, then b
        return Events(t=np.ascontiguousarray(uniq["t"]), a=np.ascontiguousarray(uniq["a"]),
                      b=np.ascontiguousarray(uniq["b"]))

    @staticmethod
    def concatenate(parts: list[Events]) -> Events:
        parts = [p for p in parts if len(p)]
        if not parts:
            return Events.empty()
        return Events(t=np.concatenate([p.t for p in parts]), a=np.concatenate([p.a for p in parts]),
                      b=np.concatenate([p.b for p in parts]))

    def to_csv(self, path: str | Path) -> None:
        """Write ``t,observer,observed`` rows (t in s with microsecond resolution)."""
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(CSV_HEADER)
            for t, a, b in zip(self.t.tolist(), self.a.tolist(), self.b.tolist()):
                w.writerow((f"{t:.6f}", a, b))

    @classmethod
    def from_csv(cls, path: str | Path) -> Events:
        """Read a CSV written by :meth:`to_csv` (or any with those three columns)."""
        path = Path(path)
        try:
            with open(path, newline="") as fh:
                reader = csv.reader(fh)
                header = next(reader, None)
                if header is None or tuple(h.strip() for h in header[:3]) != CSV_HEADER:
                    raise ValueError(f"{path}: expected header {','.join(CSV_HEADER)}, got {header}")
                rows = [r for r in reader if r]
        except OSError as exc:
            raise ValueError(f"{path}: cannot read events: {exc}") from exc
        if not rows:
            return cls.empty()
        try:
            arr = np.array([[float(r[0]), int(r[1]), int(r[2])] for r in rows], dtype=np.float64)
        except (ValueError, IndexError) as exc:
            raise ValueError(f"{path}: malformed event row: {exc}") from exc
        return cls.from_arrays(arr[:, 0], arr[:, 1].astype(np.int64), arr[:, 2].astype(np.int64))
