"""The map the swarm could have made: the arena's map over the regions an agent entered."""
import numpy as np
import pytest

from swarm_topo_ros.control.closed_loop import run_loop
from swarm_topo_ros.sim.arena import builtin_arena
from swarm_topo_ros.sim.explored import visited_regions


def test_regions_entered_restrict_the_truth_map():
    d3 = builtin_arena("d3")  # start region (left octagon, no hole) first, then the right one (1 hole)
    regions, _ = d3.map_regions()
    left = visited_regions(regions, np.array([[-300.0, 0.0], [-100.0, 50.0]]))
    assert left == [True, False]
    assert d3.truth_map(visited=left) == {"regions": [{"holes": 0}], "passages": 0}
    both = visited_regions(regions, np.array([[[300.0, 200.0]]]), left)  # (T, N, 2) frames, the answer so far kept
    assert both == [True, True] and d3.truth_map(visited=both) == d3.truth_map()
    assert visited_regions(regions, np.zeros((0, 2))) == [False, False]
    with pytest.raises(ValueError, match="2 regions"):
        d3.truth_map(visited=[True])


def test_closed_loop_reports_the_explored_map_next_to_the_arenas():
    r = run_loop(builtin_arena("d1"), 40, seed=3)  # one region: the explored map is the arena's once entered
    assert r.explored_map == builtin_arena("d1").truth_map()
    assert r.map_correct_explored == r.map_correct
