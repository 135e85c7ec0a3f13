"""Resident memory of the run's processes over sim time: bounded samples, a summary per process.  No rclpy.

The launcher samples, every ``period`` wall s, the resident set size (``VmRSS``
of ``/proc/PID/status``, MB = 2^20 bytes) of itself and of each child's
process tree (a child's own descendants, such as the base station's
estimate worker, are named ``CHILD/COMM``), with the sim time of the newest
status.  At most ``max_samples`` samples are kept: when full, every other
one is dropped and the period doubles, so a run of any length keeps an even
record of its whole life in bounded memory.

:meth:`MemoryLog.summary` gives, per process: ``start`` (the first sample
at sim time > 0, the graph up and stepping), ``quarter`` (the first at or
after a quarter of the sim time, the run warmed up), ``end`` (the last),
``peak``, and ``growth_pct``, the figure a soak is judged by (issue 22: flat
within 5 %): the peak over the second half of the sim time against the peak
over its second quarter, in %.  Peaks, not single samples: a process whose
working set changes with the phase (the estimate worker: 174-188 MB over a
2000 s soak) is flat when its peaks are, and a leak raises every later peak.  Linux only (elsewhere the
log stays empty and the summary is ``{}``).
"""
from __future__ import annotations

import os
import time
from pathlib import Path

__all__ = ["MemoryLog", "rss_mb", "parents", "descendants"]

PROC = Path("/proc")


def rss_mb(pid: int) -> float | None:
    """``VmRSS`` of ``pid`` in MB, or None (gone, or no /proc)."""
    try:
        for line in (PROC / str(pid) / "status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    except (OSError, ValueError, IndexError):
        return None
    return None


def parents() -> dict[int, tuple[int, str]]:
    """pid -> (parent pid, command name) of every live process (one scan of /proc; {} without it)."""
    parent: dict[int, tuple[int, str]] = {}
    try:
        entries = [e for e in os.listdir(PROC) if e.isdigit()]
    except OSError:
        return parent
    for e in entries:
        try:
            stat = (PROC / e / "stat").read_text()
        except OSError:
            continue
        close = stat.rfind(")")  # the command name is in parentheses and may hold spaces
        comm, rest = stat[stat.find("(") + 1:close], stat[close + 2:].split()
        if len(rest) > 1:
            parent[int(e)] = (int(rest[1]), comm)
    return parent


def descendants(pid: int, parent: dict[int, tuple[int, str]] | None = None) -> list[tuple[int, str]]:
    """(pid, command name) of every live descendant of ``pid``, nearest first, in pid order
    (``parent``: a :func:`parents` scan to reuse)."""
    parent = parents() if parent is None else parent
    out, frontier = [], {pid}
    while frontier:
        kids = sorted(p for p, (pp, _c) in parent.items() if pp in frontier)
        out += [(p, parent[p][1]) for p in kids]
        frontier = set(kids)
    return out


class MemoryLog:
    """Samples of the run's resident memory (see the module docstring).

    Args:
        period: wall s between samples at first.
        max_samples: samples kept at most (>= 4).
    """

    def __init__(self, period: float = 2.0, max_samples: int = 256) -> None:
        if period <= 0 or max_samples < 4:
            raise ValueError(f"period {period} (> 0 s), max_samples {max_samples} (>= 4)")
        self.period = float(period)
        self.max_samples = int(max_samples)
        #: (sim time s, {process name: MB}) in sample order
        self.samples: list[tuple[float, dict[str, float]]] = []
        self._next = 0.0

    def maybe_sample(self, sim_time: float | None, children: dict[str, int], now: float | None = None) -> bool:
        """Take a sample if ``period`` wall s passed: ``children`` name -> pid (the launcher is added)."""
        now = time.monotonic() if now is None else now
        if now < self._next:
            return False
        self._next = now + self.period
        mb: dict[str, float] = {}
        own = rss_mb(os.getpid())
        if own is not None:
            mb["launcher"] = own
        tree = parents() if children else {}
        for name, pid in children.items():
            v = rss_mb(pid)
            if v is None:
                continue
            mb[name] = v
            for k, (sub, comm) in enumerate(descendants(pid, tree)):
                w = rss_mb(sub)
                if w is not None:
                    mb[f"{name}/{comm}" if k == 0 else f"{name}/{comm}.{k}"] = w
        if mb:
            self.samples.append((0.0 if sim_time is None else float(sim_time), mb))
        if len(self.samples) > self.max_samples:
            self.samples = self.samples[::2]
            self.period *= 2.0
        return True

    def summary(self) -> dict[str, dict[str, float | None]]:
        """Per process: ``start``, ``quarter``, ``end``, ``peak`` (MB) and ``growth_pct`` (module docstring;
        None without samples in both the second quarter and the second half)."""
        if not self.samples:
            return {}
        t_end = max(t for t, _ in self.samples)
        out: dict[str, dict[str, float | None]] = {}
        for name in sorted({n for _, mb in self.samples for n in mb}):
            series = [(t, mb[name]) for t, mb in self.samples if name in mb]
            stepping = [v for t, v in series if t > 0] or [v for _, v in series]
            warm = [v for t, v in series if t >= t_end / 4] or stepping
            second_quarter = [v for t, v in series if t_end / 4 <= t < t_end / 2]
            second_half = [v for t, v in series if t >= t_end / 2]
            growth = None
            if second_quarter and second_half:
                before = max(second_quarter)
                growth = round(100.0 * (max(second_half) - before) / before, 1) if before > 0 else None
            out[name] = {"start": round(stepping[0], 1), "quarter": round(warm[0], 1), "end": round(series[-1][1], 1),
                         "peak": round(max(v for _, v in series), 1), "growth_pct": growth}
        return out
