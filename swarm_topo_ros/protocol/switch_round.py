"""One switch of every biobot's tau_exit through its parameter service: requests, re-sends, give-ups (pure).

The rule (``nodes/biobot_switcher.py``, ``docs/ros_graph.md``): every biobot gets a
request at once; a request not answered within ``request_timeout`` s is sent
again (setting a value is idempotent: with Fast DDS the first response of a
just-discovered client can be lost) until ``switch_timeout`` s have passed
since the switch began; the first answer of a biobot decides (accepted, or
refused with its reason) and its other requests are cancelled.  Times are on
the caller's monotonic clock (the controller: ``time.monotonic()``, wall s,
because sim time stands still while the emulator waits for the switch).

A request is anything with ``done()`` and ``cancel()`` (an rclpy future); the
caller says what an answered request means through ``refusal(request) ->
None`` (accepted) ``| str`` (why not).
"""
from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any

from swarm_topo_ros.defaults import Phase

__all__ = ["SwitchResult", "SwitchRound"]


@dataclass
class SwitchResult:
    """Outcome of one phase start: which biobots took the new tau_exit."""

    index: int
    phase: Phase
    t_sim: float  # sim time of the switch, s
    switched: list[str] = field(default_factory=list)
    failed: dict[str, str] = field(default_factory=dict)  # name -> why
    wall_s: float = 0.0  # wall time the switch took, s

    @property
    def n_switched(self) -> int:
        return len(self.switched)

    @property
    def n_failed(self) -> int:
        return len(self.failed)


@dataclass
class _Pending:
    requests: list[Any]
    last_sent: float


@dataclass
class SwitchRound:
    """The requests of one switch in flight.

    Args:
        names: the biobots to switch.
        now: when the switch begins.
        send: ``send(name) -> request``: sends one request to a biobot.
        refusal: ``refusal(answered request) -> None | reason``.
        request_timeout, switch_timeout: s (> 0).

    Attributes:
        switched: the biobots that took the value; failed: name -> why not (refused, or no answer).
    """

    names: Iterable[str]
    now: float
    send: Callable[[str], Any]
    refusal: Callable[[Any], str | None]
    request_timeout: float
    switch_timeout: float
    switched: list[str] = field(default_factory=list)
    failed: dict[str, str] = field(default_factory=dict)
    _pending: dict[str, _Pending] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not (self.request_timeout > 0 and self.switch_timeout > 0):
            raise ValueError(f"request_timeout ({self.request_timeout}) and switch_timeout "
                             f"({self.switch_timeout}) must be > 0 s")
        self.started = self.now
        self.names = list(self.names)
        for name in self.names:
            self._pending[name] = _Pending([self.send(name)], self.now)

    @property
    def complete(self) -> bool:
        """True once every biobot has answered or was given up."""
        return not self._pending

    def poll(self, now: float) -> bool:
        """Judge the answers so far, give up and re-send as due at ``now``; True once complete."""
        for name in list(self._pending):
            pend = self._pending[name]
            answered = [r for r in pend.requests if r.done()]
            if answered:
                why = self.refusal(answered[0])
                if why is None:
                    self.switched.append(name)
                else:
                    self.failed[name] = why
                self._drop(name)
            elif now - self.started >= self.switch_timeout:
                self.failed[name] = f"no answer within {self.switch_timeout:g} s ({len(pend.requests)} requests)"
                self._drop(name)
            elif now - pend.last_sent >= self.request_timeout:
                pend.requests.append(self.send(name))
                pend.last_sent = now
        return self.complete

    def _drop(self, name: str) -> None:
        for r in self._pending.pop(name).requests:
            if not r.done():
                r.cancel()
