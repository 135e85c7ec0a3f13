"""Message <-> array conversions of the node graph (no node, no executor: reusable by recorder/replay).

- times: ``builtin_interfaces/Time`` <-> integer ns <-> seconds (sim time);
- tags: ``EncounterTag`` messages -> ``(t_ns, observer, observed)`` arrays
  (admission into events is the base station's tag filter);
- ``TopologyEstimate`` -> ``Barcode`` message -> JSON-native dict.
"""
from __future__ import annotations

import math
from collections.abc import Iterable, Mapping

import numpy as np
from builtin_interfaces.msg import Time
from std_msgs.msg import Header

from swarm_topo_msgs.msg import Barcode, EncounterTag, PersistenceInterval

from ..control.phase_record import complex_pieces
from ..jsonio import json_number
from ..protocol.tag_admission import REASONS
from ..timebase import ns_to_seconds, ns_to_stamp, seconds_to_ns, stamp_to_ns

__all__ = [
    "time_to_ns", "ns_to_time", "seconds_to_time", "time_to_seconds",
    "make_tag", "tags_to_arrays", "estimate_to_barcode", "barcode_to_dict", "barcode_rejections", "barcode_pieces",
]


def time_to_ns(stamp: Time) -> int:
    """A ROS time as integer nanoseconds."""
    return stamp_to_ns(stamp.sec, stamp.nanosec)


def ns_to_time(ns: int) -> Time:
    """Integer nanoseconds (>= 0) as a ROS time."""
    ns = int(ns)
    if ns < 0:
        raise ValueError(f"a sim time must be >= 0, got {ns} ns")
    sec, nanosec = ns_to_stamp(ns)
    return Time(sec=sec, nanosec=nanosec)


def seconds_to_time(t: float) -> Time:
    """Sim time ``t`` (s, finite, >= 0) as a ROS time."""
    if not math.isfinite(t):
        raise ValueError(f"a stamp must be finite, got {t}")
    return ns_to_time(seconds_to_ns(t))


def time_to_seconds(stamp: Time) -> float:
    """A ROS time in s (rounded to 9 decimals, like the simulator's clock)."""
    return float(ns_to_seconds(time_to_ns(stamp)))


def make_tag(t_ns: int, observer: int, observed: int) -> EncounterTag:
    """One tag: stamp ``t_ns`` (ns sim time), ``observer`` met ``observed``."""
    return EncounterTag(stamp=ns_to_time(t_ns), observer=int(observer), observed=int(observed))


def tags_to_arrays(tags: Iterable[EncounterTag]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t_ns int64, observer int64, observed int64) arrays of ``tags`` (in their order)."""
    rows = [(time_to_ns(m.stamp), m.observer, m.observed) for m in tags]
    if not rows:
        z = np.zeros(0, dtype=np.int64)
        return z, z.copy(), z.copy()
    arr = np.asarray(rows, dtype=np.int64)
    return arr[:, 0].copy(), arr[:, 1].copy(), arr[:, 2].copy()


def estimate_to_barcode(est, *, stamp_s: float | None = None, phase: str = "", motion: str = "",
                        phase_end: bool = False, tags_received: int = 0, tags_dropped: int = 0,
                        tags_admitted: int = 0, tags_excess: int = 0,
                        tags_rejected: Mapping[str, int] | None = None) -> Barcode:
    """A ``Barcode`` message from a ``TopologyEstimate`` (``topology.pipeline``).

    ``header.stamp`` is ``stamp_s`` (s) or, by default, the window end: the
    sim time the estimate is *for*, which keeps the message deterministic.
    Intervals are dims 0 then 1, each longest first; ``death = inf`` kept.
    The tag counts are the base station's (``tags_rejected``: reason -> tags,
    as ``rejected_reasons`` / ``rejected_counts``, in the order given).
    """
    t0, t1 = (float(est.window[0]), float(est.window[1]))
    msg = Barcode()
    msg.header = Header(stamp=seconds_to_time(t1 if stamp_s is None else stamp_s), frame_id="")
    msg.window_start = t0
    msg.window_end = t1
    msg.n_events_window = int(est.n_events_window)
    msg.n_events = int(est.n_events_used)
    msg.n_landmarks = int(est.n_landmarks)
    msg.nu = int(est.nu)
    msg.persistence_threshold = float(est.threshold)
    msg.filtration_end = float(est.filtration_end)
    intervals = []
    for dim in (0, 1):
        for birth, death in np.asarray(est.barcode.intervals(dim), dtype=np.float64).reshape(-1, 2):
            intervals.append(PersistenceInterval(dimension=dim, birth=float(birth), death=float(death)))
    msg.intervals = intervals
    msg.betti = [int(b) for b in est.betti]
    msg.verdict = str(est.verdict)
    msg.confidence = float(est.confidence)
    msg.reasons = [str(r) for r in est.reasons]
    msg.previous_betti = [] if est.previous_betti is None else [int(b) for b in est.previous_betti]
    msg.phase = phase
    msg.motion = motion
    msg.phase_end = bool(phase_end)
    msg.tags_received = int(tags_received)
    msg.tags_dropped = int(tags_dropped)
    msg.tags_admitted = int(tags_admitted)
    msg.tags_excess = int(tags_excess)
    rejected = dict(tags_rejected or {})
    msg.rejected_reasons = [str(r) for r in rejected]
    msg.rejected_counts = [int(c) for c in rejected.values()]
    return msg


def barcode_rejections(msg: Barcode) -> dict[str, int]:
    """reason -> tags refused, from a Barcode (every known reason, zeros included, then any other)."""
    out = dict.fromkeys(REASONS, 0)
    out.update({str(r): int(c) for r, c in zip(msg.rejected_reasons, msg.rejected_counts)})
    return out


def barcode_pieces(msg: Barcode) -> int:
    """Components of the landmark complex a Barcode describes: its dimension-0 bars that never die."""
    return complex_pieces(iv.death for iv in msg.intervals if iv.dimension == 0)


def barcode_to_dict(msg: Barcode) -> dict:
    """A ``Barcode`` message as a JSON-native dict (strict JSON: inf as the string "inf")."""
    bars: dict[str, list] = {"h0": [], "h1": []}
    for iv in msg.intervals:
        bars.setdefault(f"h{iv.dimension}", []).append([json_number(iv.birth), json_number(iv.death)])
    return {
        "stamp": time_to_seconds(msg.header.stamp),
        "window": [json_number(msg.window_start), json_number(msg.window_end)],
        "n_events_window": int(msg.n_events_window),
        "n_events": int(msg.n_events),
        "n_landmarks": int(msg.n_landmarks),
        "nu": int(msg.nu),
        "persistence_threshold": json_number(msg.persistence_threshold),
        "filtration_end": json_number(msg.filtration_end),
        "barcode": bars,
        "betti": [int(b) for b in msg.betti],
        "verdict": msg.verdict,
        "confidence": json_number(msg.confidence),
        "reasons": list(msg.reasons),
        "previous_betti": [int(b) for b in msg.previous_betti],
        "phase": msg.phase,
        "motion": msg.motion,
        "phase_end": bool(msg.phase_end),
        "tags_received": int(msg.tags_received),
        "tags_dropped": int(msg.tags_dropped),
        "tags_admitted": int(msg.tags_admitted),
        "tags_excess": int(msg.tags_excess),
        "tags_rejected": barcode_rejections(msg),
    }
