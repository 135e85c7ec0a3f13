"""The smallest hole an interior estimate resolves, from its persistence threshold (pure)."""
import math

import pytest

from swarm_topo_ros.defaults import EXPLORED, TOPOLOGY
from swarm_topo_ros.topology.hole_resolution import hole_resolution


def test_the_resolution_grows_with_the_threshold_beyond_the_datasheets_and_never_below_its_own():
    ref, d = TOPOLOGY.resolution_reference_threshold, EXPLORED.resolved_hole_diameter
    assert hole_resolution(ref) == d and hole_resolution(0.3 * ref) == d
    assert hole_resolution(2.0 * ref) == pytest.approx(2.0 * d)
    assert hole_resolution(2.0 * ref, explored=EXPLORED.__class__(resolved_hole_diameter=250.0)) == 500.0
    for bad in (None, 0.0, -1.0, math.inf, math.nan):
        assert hole_resolution(bad) is None
