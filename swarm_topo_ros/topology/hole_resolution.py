"""The smallest hole an interior estimate resolves, in mm, from its own persistence threshold (pure).

The significance rule is scale-free (:mod:`.significance`): a bar counts as
a feature only if it is at least ``min_persistence_fraction`` of its
component's filtration end, the metric diameter of the explored space (s).
A hole of a given size gives a bar that shrinks only a little with the
arena (250 mm at the paper's density: medians 7.0 and 4.7 s in rooms of
0.8 and 2 m), while the filtration end, and with it the threshold, doubles
(docs/resolution.md "Arena size").  So the smallest hole an estimate can
count grows with its threshold: a 250 mm hole is seen in 20/20 held-out
estimates of an 800 mm room and 3/20 of a 2 m one.

The resolution datasheet measured the resolution ``resolved_hole_diameter``
(200 mm) for estimates whose thresholds were at most
``resolution_reference_threshold`` s (its 95th percentile over the
datasheet's tuning trials at the paper's density).  An estimate with a
larger threshold resolves holes from

    d_res = resolved_hole_diameter x threshold / resolution_reference_threshold   (mm)

on, and one with a smaller threshold from ``resolved_hole_diameter``
(nothing finer was shown).  With ``TopologyParams.max_floor`` at the reference
threshold (the default since session 26) an interior estimate's threshold
never exceeds it, so it states ``resolved_hole_diameter``; the proportional
form serves the scale-free floor (``max_floor`` None).  The proportionality is the scale-free rule's
own; the reference threshold is a fit to the tuning trials, checked on
held-out seeds and other arena sizes in docs/resolution.md.
"""
from __future__ import annotations

import math

from ..defaults import EXPLORED, TOPOLOGY, ExploredParams, TopologyParams

__all__ = ["hole_resolution"]


def hole_resolution(threshold: float | None, topology: TopologyParams = TOPOLOGY,
                    explored: ExploredParams = EXPLORED) -> float | None:
    """The smallest hole diameter (mm) an interior estimate of persistence threshold ``threshold`` (s)
    resolves (module docstring); None when the threshold is not known (None, not finite, or <= 0)."""
    if threshold is None or not math.isfinite(threshold) or threshold <= 0:
        return None
    ratio = float(threshold) / topology.resolution_reference_threshold
    return float(explored.resolved_hole_diameter * max(1.0, ratio))
