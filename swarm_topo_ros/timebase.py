"""The one time base of the project: sim time in s and in integer ns, and the tolerance on it.

Sim time is kept as float seconds rounded to 9 decimals (the simulator's
clock, ``Swarm.t``) and travels as integer nanoseconds (ROS ``Time`` stamps,
bag timestamps, :class:`~swarm_topo_ros.topology.event_store.EventStore`).
Every conversion and every "same instant" comparison in the package goes
through this module; nothing here imports rclpy.
"""
from __future__ import annotations

from typing import overload

import numpy as np

#: Nanoseconds per second.
NS_PER_S = 1_000_000_000
#: Two sim times closer than this are the same instant, s (sim times are rounded to 1e-9 s).
TIME_TOL = 1e-9
#: Two sim times match within this after a float round trip (a message's float seconds against a
#: multiple of the step ``dt``, a window end against a decision time), s.
MATCH_TOL = 1e-6


def seconds_to_ns(t: float) -> int:
    """Sim time ``t`` (s) as integer nanoseconds (rounded to the nearest ns)."""
    return int(round(float(t) * NS_PER_S))


@overload
def ns_to_seconds(ns: int | np.integer) -> float: ...
@overload
def ns_to_seconds(ns: np.ndarray) -> np.ndarray: ...
def ns_to_seconds(ns):
    """Nanoseconds (int, or int array of any shape) to seconds (float, or float64 array of that shape),
    rounded to 9 decimals like the simulator's clock."""
    return np.round(np.asarray(ns, dtype=np.int64) / NS_PER_S, 9) if np.ndim(ns) else round(int(ns) / NS_PER_S, 9)


def stamp_to_ns(sec: int, nanosec: int) -> int:
    """A ``builtin_interfaces/Time``'s ``(sec, nanosec)`` as integer nanoseconds."""
    return int(sec) * NS_PER_S + int(nanosec)


def stamp_to_seconds(sec: int, nanosec: int) -> float:
    """A ``builtin_interfaces/Time``'s ``(sec, nanosec)`` as sim time, s (rounded to 9 decimals)."""
    return round(stamp_to_ns(sec, nanosec) / NS_PER_S, 9)


def ns_to_stamp(ns: int) -> tuple[int, int]:
    """Integer nanoseconds (>= 0) as ``(sec, nanosec)`` of a ``builtin_interfaces/Time``."""
    ns = int(ns)
    return ns // NS_PER_S, ns % NS_PER_S
