"""The base station's estimate settings (subsamples, quorum, boundary growth) as ROS parameters: read,
and refused with the reason when impossible."""
from __future__ import annotations

import pytest

pytest.importorskip("rclpy")

from rclpy.node import Node
from rclpy.parameter import Parameter
from ros_support import make_context

from swarm_topo_ros.nodes.base_station_params import declare_base_station_params


def _declare(tmp_path, **values):
    ctx = make_context(tmp_path / "ros_log")
    node = Node("base_station_params_test", context=ctx,
                parameter_overrides=[Parameter(k, value=v) for k, v in values.items()])
    try:
        return declare_base_station_params(node)
    finally:
        node.destroy_node()
        ctx.try_shutdown()


def test_subsamples_and_quorum_reach_the_estimate(tmp_path):
    assert _declare(tmp_path).topology.subsamples == 1
    t = _declare(tmp_path, subsamples=5, subsample_quorum=4).topology
    assert (t.subsamples, t.subsample_quorum) == (5, 4)
    assert _declare(tmp_path, subsamples=3).topology.subsample_quorum is None  # 0: a majority
    assert _declare(tmp_path).topology.confirm_boundary_growth  # the default since session 16
    assert not _declare(tmp_path, confirm_boundary_growth=False).topology.confirm_boundary_growth
    assert _declare(tmp_path, confirm_merged_components=True).topology.confirm_merged_components
    assert not _declare(tmp_path).topology.confirm_merged_components
    assert _declare(tmp_path, components_from_agent_groups=True).topology.components_from_agent_groups
    assert not _declare(tmp_path).topology.components_from_agent_groups
    assert _declare(tmp_path).topology.join_met_pieces  # the default since session 21
    assert not _declare(tmp_path, join_met_pieces=False).topology.join_met_pieces


def test_the_metric_is_a_parameter_and_a_bad_motion_is_refused_with_the_reason(tmp_path):
    assert _declare(tmp_path).topology.walk_metric_motions == ("RW",)  # the default since session 24
    assert _declare(tmp_path, walk_metric_motions="").topology.walk_metric_motions == ()  # the paper's metric
    assert _declare(tmp_path, walk_metric_motions="rw, NM").topology.walk_metric_motions == ("RW", "NM")
    with pytest.raises(ValueError, match="unknown motion XX"):
        _declare(tmp_path, walk_metric_motions="RW,XX")


def test_the_floor_cap_is_a_parameter_and_a_bad_one_is_refused(tmp_path):
    assert _declare(tmp_path).topology.max_floor == 3.556  # the default since session 26
    assert _declare(tmp_path, max_floor=0.0).topology.max_floor is None  # 0: the scale-free floor alone
    with pytest.raises(ValueError, match="max_floor"):
        _declare(tmp_path, max_floor=-1.0)


def test_an_impossible_quorum_is_refused_with_the_reason(tmp_path):
    with pytest.raises(ValueError, match="subsample_quorum must be between 1 and subsamples"):
        _declare(tmp_path, subsamples=3, subsample_quorum=4)
    with pytest.raises(ValueError, match="subsamples must be >= 1"):
        _declare(tmp_path, subsamples=0)
