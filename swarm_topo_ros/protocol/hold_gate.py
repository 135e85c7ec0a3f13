"""When the emulator may take its next step: the holds of ``docs/ros_graph.md`` (pure, clock-independent).

- ``duration``: the run ends at this sim time (s); a ``finished`` controller
  phase with a finite ``t_end`` ends it there under ``controller_hold``.
- ``controller_hold``: wait for the first ``/controller/phase`` and never pass
  the current phase's ``t_end`` (the controller switches every biobot there).
- ``max_lead``: never more than this (s) ahead of the newest barcode's
  ``window_end`` (the base station keeps up).
- ``recorder_hold``: never more than ``max_lead`` s ahead of the sim time
  through which the recorder's bag holds every tag, nor more than
  ``recorder_backlog`` tags published and not yet in the bag (the recorder
  keeps up: its reader never reaches its sample cap, so nothing is lost).
- subscriber matching (:class:`SubscriberGate`): before the first step, every
  biobot's tag writer and the status writer must have the expected readers,
  and then ``settle`` more seconds must pass (a writer sees a match before the
  reader does; a tag sent in between is lost for a volatile reader).

Sim times are s; the settle time is measured on whatever monotonic clock the
caller passes as ``now`` (the emulator: ``time.monotonic()``, wall s).
"""
from __future__ import annotations

import math
from collections.abc import Callable

from swarm_topo_ros.defaults import ROS
from swarm_topo_ros.timebase import TIME_TOL

__all__ = ["HoldGate", "SubscriberGate", "bag_holds"]


def bag_holds(recorded_through: float, tags_recorded: int, t: float, tags_published: int,
              tol: float = TIME_TOL) -> bool:
    """Whether a recorder whose bag holds every tag through ``recorded_through`` (s), ``tags_recorded`` in
    all, has the whole run up to sim time ``t`` (s) and its ``tags_published`` tags."""
    return recorded_through + tol >= t and tags_recorded >= tags_published


class HoldGate:
    """The sim-time holds of one run.

    Args:
        duration: stop after this much sim time, s (inf: until stopped).
        controller_hold: honour ``/controller/phase``.
        max_lead: s ahead of the newest barcode's window end (inf: no limit).
        t0: the sim time the run starts at, s.
        recorder_hold: honour the recorder's progress (:meth:`on_recorder`).
        recorder_backlog: with ``recorder_hold``, tags that may be published and not yet recorded.

    Attributes:
        done: True once ``duration`` is reached (or set by the caller on an error).
        phase_hold: ``t_end`` of the current controller phase, s (inf after ``finished``; None before any).
        newest_window_end: the newest barcode window end seen, s.
        recorded_through: sim time through which the recorder's bag holds every tag, s (t0 before any).
        tags_recorded: tags the recorder has written (0 before any progress).
    """

    def __init__(self, duration: float, controller_hold: bool, max_lead: float, t0: float = 0.0,
                 recorder_hold: bool = False, recorder_backlog: int = ROS.recorder_max_backlog) -> None:
        if not (duration >= 0 and max_lead >= 0):
            raise ValueError(f"duration ({duration}) and max_lead ({max_lead}) must be >= 0 s")
        self.duration = float(duration)
        self.controller_hold = bool(controller_hold)
        self.max_lead = float(max_lead)
        self.phase_hold: float | None = None
        self.newest_window_end = float(t0)
        self.done = self.duration <= TIME_TOL
        if recorder_backlog < 1:
            raise ValueError(f"recorder_backlog ({recorder_backlog}) must be >= 1 tag")
        self.recorder_hold = bool(recorder_hold)
        self.recorder_backlog = int(recorder_backlog)
        self.recorded_through = float(t0)
        self.tags_recorded = 0

    def on_phase(self, t_end: float, finished: bool, t: float) -> None:
        """A controller phase message (its ``t_end``, s, and ``finished``) at sim time ``t`` (s)."""
        self.phase_hold = math.inf if finished else float(t_end)
        if finished and self.controller_hold and math.isfinite(t_end):
            # the run is over at the controller's last t_end (an adaptive controller ends before duration)
            self.duration = min(self.duration, float(t_end))
            self.done = self.done or t >= self.duration - TIME_TOL

    def on_barcode(self, window_end: float) -> bool:
        """A barcode's window end (s); True if it may release a ``max_lead`` hold (finite)."""
        if not math.isfinite(window_end):
            return False
        self.newest_window_end = max(self.newest_window_end, float(window_end))
        return True

    def on_recorder(self, recorded_through: float, tags_recorded: int) -> None:
        """The recorder's progress: its bag holds every tag through ``recorded_through`` (s), and
        ``tags_recorded`` tags in all (only ever moves forward)."""
        self.recorded_through = max(self.recorded_through, float(recorded_through))
        self.tags_recorded = max(self.tags_recorded, int(tags_recorded))

    def recorder_behind(self, t: float, tags_published: int) -> str | None:
        """With ``recorder_hold``: what the bag still lacks of the run up to ``t`` (s) and its
        ``tags_published`` tags (None when it holds all of it, or without the hold)."""
        if not self.recorder_hold or bag_holds(self.recorded_through, self.tags_recorded, t, tags_published):
            return None
        return (f"the recorder holds {self.tags_recorded} of {tags_published} tags, every tag only "
                f"through {self.recorded_through:g} s")

    def after_step(self, t: float) -> None:
        """The world has reached sim time ``t`` (s)."""
        if self.duration - t <= TIME_TOL:
            self.done = True

    def hold_until(self, t: float) -> float:
        """Sim time (s) the run will not pass until released (inf if no hold); ``t``: now, s."""
        h = math.inf
        if self.controller_hold:
            h = t if self.phase_hold is None else self.phase_hold
        h = min(h, self.newest_window_end + self.max_lead)
        if self.recorder_hold:
            h = min(h, self.recorded_through + self.max_lead)
        return h

    def blocked(self, t: float, dt: float, tags_published: int = 0) -> str | None:
        """Why the step from ``t`` to ``t + dt`` (s) cannot be taken now (None if it can);
        ``tags_published``: the tags published so far (for the recorder's backlog)."""
        if self.done:
            return "duration reached"
        if self.controller_hold and self.phase_hold is None:
            return "waiting for the first /controller/phase"
        hold = self.hold_until(t)
        if round(t + dt, 9) > hold + TIME_TOL:
            return f"held at {hold:g} s"
        if self.recorder_hold and tags_published - self.tags_recorded > self.recorder_backlog:
            return f"held: the recorder is more than {self.recorder_backlog} tags behind"
        return None


class SubscriberGate:
    """Readers to wait for before the first step, then ``settle`` more (clock of ``now``).

    Args:
        min_tag: matched readers every biobot's tag writer needs.
        min_status: matched readers the status writer needs.
        settle: s to wait once both are met.

    Attributes:
        ok: True once passed (for good: later losses of readers do not block).
        matched_at, settled_at: ``now`` when the readers were (last) all matched / the gate opened.
    """

    def __init__(self, min_tag: int, min_status: int, settle: float) -> None:
        self.min_tag = int(min_tag)
        self.min_status = int(min_status)
        self.settle = float(settle)
        self.ok = self.min_tag <= 0 and self.min_status <= 0
        self.matched_at: float | None = None
        self.settled_at: float | None = None

    def check(self, now: float, tag_readers: Callable[[], int], status_readers: Callable[[], int]) -> str | None:
        """Why the first step must wait (None once passed).  ``tag_readers()``: the fewest matched readers
        of any biobot's tag writer; ``status_readers()``: those of the status writer (called only while
        the gate is closed: they cost a middleware call per writer)."""
        if self.ok:
            return None
        n_tag = tag_readers()
        if n_tag < self.min_tag:
            self.matched_at = None
            return f"waiting for {self.min_tag} tag subscribers (have {n_tag})"
        n_status = status_readers()
        if n_status < self.min_status:
            self.matched_at = None
            return f"waiting for {self.min_status} status subscribers (have {n_status})"
        if self.matched_at is None:
            self.matched_at = now
        if now - self.matched_at < self.settle:
            return f"tag subscribers matched; settling {self.settle} s"
        self.ok = True
        self.settled_at = now
        return None
