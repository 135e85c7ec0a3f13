"""Barcode latency in bounded memory: from the status that closed a window to the barcode of it (pure).

The latency of a barcode is the wall time from the arrival of the first
``SwarmStatus`` whose stamp is >= the barcode's ``window_end`` (the emulator
publishes it right after the tags of the step that reached the window's
end) to the arrival of the barcode.  :class:`BarcodeLatency` keeps the
arrivals of the last ``kept`` statuses only, and takes each barcode's
latency when it arrives, or, if it came before the status of its window end,
when that status arrives.  A barcode whose status was already forgotten is
counted in :attr:`BarcodeLatency.unknown` (none in a launched run: a barcode
never lags its window end by more than ``max_lead`` s of sim time).  A
barcode that arrives before that status has latency 0: the base station
cannot compute it before the status was published (it waits for the same
status on its own subscription), so the monitor's copy of the status was
simply delivered later than the barcode (seen once, by 4 ms, in a loaded
full test run).
"""
from __future__ import annotations

import bisect
from collections import deque

from ..timebase import MATCH_TOL

__all__ = ["BarcodeLatency"]


class BarcodeLatency:
    """Status and barcode arrivals in, latencies out (see the module docstring).

    Args:
        kept: status arrivals kept (>= 1).
        eps: stamps within this of a window end count as reaching it, s.

    Attributes:
        latencies: (window_end s, phase_end, latency wall s) per barcode, in the order taken.
        unknown: barcodes whose window end's status arrival was forgotten.
    """

    def __init__(self, kept: int, eps: float = MATCH_TOL) -> None:
        if kept < 1:
            raise ValueError(f"kept must be >= 1, got {kept}")
        self.eps = float(eps)
        self._arrivals: deque[tuple[float, float]] = deque(maxlen=int(kept))
        self._seen = 0
        self._pending: list[tuple[float, bool, float]] = []
        self.latencies: list[tuple[float, bool, float]] = []
        self.unknown = 0

    @property
    def statuses(self) -> int:
        """Statuses of a new stamp seen so far (kept or not)."""
        return self._seen

    def status(self, stamp: float, arrived: float) -> None:
        """A status of sim time ``stamp`` s arrived at wall ``arrived`` s (an older or equal stamp is ignored)."""
        if self._arrivals and stamp <= self._arrivals[-1][0]:
            return
        self._arrivals.append((float(stamp), float(arrived)))
        self._seen += 1
        if self._pending:
            pending, self._pending = self._pending, []
            for b in pending:
                self.barcode(*b)

    def barcode(self, window_end: float, phase_end: bool, arrived: float) -> None:
        """A barcode of window end ``window_end`` s arrived at wall ``arrived`` s."""
        arrivals = self._arrivals
        k = bisect.bisect_left(arrivals, window_end - self.eps, key=lambda a: a[0])
        if k == len(arrivals):
            self._pending.append((float(window_end), bool(phase_end), float(arrived)))
        elif k == 0 and self._seen > len(arrivals) and arrivals[0][0] > window_end + self.eps:
            self.unknown += 1
        else:
            latency = max(0.0, float(arrived) - arrivals[k][1])
            self.latencies.append((float(window_end), bool(phase_end), latency))
