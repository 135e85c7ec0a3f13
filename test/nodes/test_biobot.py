"""Biobot nodes: tau_exit through the parameter service (from another node), accepted and refused."""
from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("rclpy")
pytest.importorskip("swarm_topo_msgs.msg")

from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from ros_support import spin_until

from swarm_topo_ros.nodes.biobot import BiobotNode
from swarm_topo_ros.nodes.emulator import EmulatorNode
from swarm_topo_ros.sim.arena import load_arena
from swarm_topo_ros.sim.motion import Swarm


def _set(executor, client, param) -> SetParametersResult:
    fut = client.set_parameters([param])
    assert spin_until(executor, fut.done, timeout=10.0), "no answer from the parameter service"
    (res,) = fut.result().results
    return res


@pytest.fixture
def three_biobots(ros_context, executor):
    swarm = Swarm(load_arena("d1"), 3, seed=1)
    bots = [BiobotNode(swarm, i, context=ros_context) for i in range(3)]
    caller = Node("caller", context=ros_context)
    for n in [*bots, caller]:
        executor.add_node(n)
    client = AsyncParameterClient(caller, "biobot_001")
    assert spin_until(executor, client.services_are_ready, timeout=10.0)
    yield swarm, bots, client
    for n in [*bots, caller]:
        n.destroy_node()


@pytest.mark.parametrize("param, words", [
    (Parameter("tau_exit", Parameter.Type.DOUBLE, math.nan), "NaN"),
    (Parameter("tau_exit", Parameter.Type.DOUBLE, -1.0), ">= 0"),
    (Parameter("tau_exit", Parameter.Type.STRING, "WF"), "type"),
    (Parameter("tau_exit", Parameter.Type.BOOL, True), "type"),
])
def test_bad_tau_exit_is_refused_with_a_reason(executor, three_biobots, param, words):
    swarm, bots, client = three_biobots
    before = swarm.tau_exit.copy()
    res = _set(executor, client, param)
    assert not res.successful
    assert words in res.reason
    np.testing.assert_array_equal(swarm.tau_exit, before)
    assert bots[1].get_parameter("tau_exit").value == before[1]


def test_good_tau_exit_changes_only_that_agent(executor, three_biobots):
    swarm, bots, client = three_biobots
    res = _set(executor, client, Parameter("tau_exit", Parameter.Type.DOUBLE, math.inf))
    assert res.successful, res.reason
    assert swarm.tau_exit.tolist() == [7.69, math.inf, 7.69]
    # an integer is accepted as a double (``tau_exit:=0``)
    res = _set(executor, client, Parameter("tau_exit", Parameter.Type.INTEGER, 0))
    assert res.successful, res.reason
    assert swarm.tau_exit.tolist() == [7.69, 0.0, 7.69]
    value = bots[1].get_parameter("tau_exit")
    assert value.type_ == Parameter.Type.DOUBLE and value.value == 0.0


def test_tau_exit_zero_on_one_wall_follower_makes_it_leave(ros_context, executor):
    """WF swarm: the agent switched to tau_exit = 0 leaves the wall, the other wall followers stay."""
    emu = EmulatorNode(context=ros_context, parameter_overrides=[
        Parameter("arena", value="d1"), Parameter("agents", value=12), Parameter("seed", value=3),
        Parameter("tau_exit", value=math.inf), Parameter("init", value="uniform"),
        Parameter("duration", value=2000.0), Parameter("log_period", value=1000.0)])
    caller = Node("caller", context=ros_context)
    for n in [*emu.all_nodes(), caller]:
        executor.add_node(n)
    emu.start(executor)
    swarm = emu.swarm
    assert spin_until(executor, lambda: swarm.on_wall.sum() >= 3, timeout=60.0), "agents never reached the wall"
    k = int(np.flatnonzero(swarm.on_wall)[0])
    client = AsyncParameterClient(caller, f"biobot_{k:03d}")
    assert spin_until(executor, client.services_are_ready, timeout=10.0)
    res = _set(executor, client, Parameter("tau_exit", Parameter.Type.DOUBLE, 0.0))
    assert res.successful, res.reason
    assert swarm.tau_exit[k] == 0.0 and np.all(np.isinf(np.delete(swarm.tau_exit, k)))
    stayers = np.flatnonzero(swarm.on_wall)
    stayers = stayers[stayers != k]
    assert stayers.size >= 2
    s0 = emu.steps
    k_on_wall, stayers_on_wall = [], []
    while emu.steps < s0 + 100:
        n = emu.steps
        executor.spin_once(timeout_sec=0.1)
        if emu.steps != n:
            k_on_wall.append(bool(swarm.on_wall[k]))
            stayers_on_wall.append(bool(swarm.on_wall[stayers].all()))
    assert not k_on_wall[0], "tau_exit = 0 must make the agent leave at the next step"
    assert np.mean(k_on_wall) < 0.5
    assert all(stayers_on_wall), "wall followers with tau_exit = inf must stay on the wall"
    emu.destroy_node()
    caller.destroy_node()


def test_emulator_takes_a_switchs_draws_in_agent_order_whatever_the_request_order(ros_context, executor):
    """Requests in reverse order (and one re-sent) give the closed loop's set_tau_exit(slice(None), v) exactly."""
    import copy

    emu = EmulatorNode(context=ros_context, parameter_overrides=[
        Parameter("arena", value="d1"), Parameter("agents", value=8), Parameter("seed", value=5),
        Parameter("tau_exit", value=math.inf), Parameter("init", value="uniform")])
    caller = Node("caller", context=ros_context)
    for n in [*emu.all_nodes(), caller]:
        executor.add_node(n)
    swarm = emu.swarm
    while swarm.on_wall.sum() < 3:
        emu.step_once()
    ref = copy.deepcopy(swarm)
    clients = [AsyncParameterClient(caller, f"biobot_{i:03d}") for i in range(swarm.n)]
    assert spin_until(executor, lambda: all(c.services_are_ready() for c in clients), timeout=10.0)
    for i in [*reversed(range(swarm.n)), 2]:  # biobot_002's request twice (a re-send)
        assert _set(executor, clients[i], Parameter("tau_exit", Parameter.Type.DOUBLE, 3.0)).successful
    assert swarm.tau_exit.tolist() == [3.0] * swarm.n  # visible at once; the draws come with the next step
    emu.step_once()
    ref.set_tau_exit(slice(None), 3.0)
    ref.step()
    np.testing.assert_array_equal(swarm.pos, ref.pos)
    np.testing.assert_array_equal(swarm.exit_left, ref.exit_left)
    emu.destroy_node()
    caller.destroy_node()


PARAMETER_SERVICES = {"describe_parameters", "get_parameter_types", "get_parameters", "list_parameters",
                      "set_parameters", "set_parameters_atomically"}


def test_a_biobot_has_what_ros2_param_and_node_list_use_and_no_more(executor, three_biobots, ros_context):
    """The six parameter services (``ros2 param`` waits for all six), no type description service, no rosout."""
    swarm, bots, client = three_biobots
    caller = client.node
    assert {f"biobot_{i:03d}" for i in range(3)} <= set(caller.get_node_names())  # ros2 node list
    services = dict(caller.get_service_names_and_types_by_node("biobot_001", "/"))
    assert {name.rsplit("/", 1)[1] for name in services} == PARAMETER_SERVICES
    assert services["/biobot_001/set_parameters"] == ["rcl_interfaces/srv/SetParameters"]
    publishers = {name for name, _ in caller.get_publisher_names_and_types_by_node("biobot_001", "/")}
    assert publishers == {"/encounter_tags", "/parameter_events"}  # no /rosout
    # ros2 param list / get / describe: the stock services answer
    fut = client.list_parameters()
    assert spin_until(executor, fut.done, timeout=10.0)
    assert "tau_exit" in fut.result().result.names
    fut = client.get_parameters(["tau_exit"])
    assert spin_until(executor, fut.done, timeout=10.0)
    assert fut.result().values[0].double_value == swarm.tau_exit[1]
    fut = client.describe_parameters(["tau_exit"])
    assert spin_until(executor, fut.done, timeout=10.0)
    (desc,) = fut.result().descriptors
    assert desc.name == "tau_exit" and "wall" in desc.description
    assert bots[1].get_parameter("start_type_description_service").value is False
