"""One biobot of the emulated swarm as a real rclpy node (``biobot_000``, ``biobot_001``, ...).

A biobot node is the ROS face of one agent of the emulator's
:class:`~swarm_topo_ros.sim.motion.Swarm`:

- parameter ``tau_exit`` (double, s; ``inf`` = pure wall following, ``0`` =
  pure random walk): setting it through the node's parameter services changes
  that agent's mean time on the wall.  NaN, negative and non-numeric values
  are refused with ``SetParametersResult(successful=False, reason=...)`` and
  leave the agent unchanged.  An integer value (``tau_exit := 0``) is accepted
  and stored as a double;
- a publisher of ``EncounterTag`` on ``/encounter_tags``, or on its shard
  topic ``/encounter_tags/shard_K`` in a sharded run (``protocol/tag_shards.py``; reliable, keep_last
  ``ROS.tag_qos_depth``, volatile): one tag ``(stamp, observer=self,
  observed=other)`` per contact onset of this agent, with its MAC when the run
  authenticates tags (``protocol/tag_auth.py``).

The node does not subscribe to ``/clock``: its stamps are the sim times the
emulator hands it (250 clock subscriptions in one process would cost 250
deliveries of every clock tick for nothing).

Endpoints: the six parameter services (``ros2 param list/get/set/describe``
call list/describe/get/set, and a client such as rclpy's
``AsyncParameterClient.wait_for_services`` waits for all six), the tag
publisher and rclpy's ``/parameter_events`` publisher (rclpy 7.1 has no
option to leave it out), no ``/rosout`` (``enable_rosout=False``) and no
``~/get_type_description`` service (``start_type_description_service``
false, a read-only parameter of every Jazzy node).  Each DDS endpoint of the
emulator's participant costs more to create the more there are (Fast DDS
pairs a new endpoint with every local one), and every other process of the
graph has to discover it: the type description service was 2 of 16
endpoints per biobot, about 15 % of the creation time of 250 biobots
(``bench/bench_ros_graph.py`` part A: 3.27 -> 2.74 s, best of 4).

Biobot nodes live in the emulator's process and share its executor
(``emulator.py``); this module's :func:`main` runs a swarm of one for a demo.
"""
from __future__ import annotations

from collections.abc import Callable, Sequence

from rcl_interfaces.msg import ParameterDescriptor, ParameterType, SetParametersResult
from rclpy.context import Context
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.type_description_service import START_TYPE_DESCRIPTION_SERVICE_PARAM

from swarm_topo_msgs.msg import EncounterTag
from swarm_topo_ros.defaults import ROS, biobot_name
from swarm_topo_ros.nodes.convert import ns_to_time
from swarm_topo_ros.nodes.qos import tag_qos
from swarm_topo_ros.protocol.tag_auth import TagAuth
from swarm_topo_ros.protocol.tag_cdr import ZERO_MAC, encode_tag
from swarm_topo_ros.sim.motion import Swarm, validate_tau_exit

TAU_EXIT_DESCRIPTION = ("mean time on the wall before leaving it, s (inf = pure wall following, "
                        "0 = pure random walk, 7.69 = natural motion); NaN and negative values are refused")


class BiobotNode(Node):
    """The node of agent ``index`` of ``swarm``.

    Args:
        swarm: the emulator's swarm (this node changes ``swarm.tau_exit[index]``).
        index: agent id, 0 <= index < swarm.n; the node is named ``biobot_NNN``.
        context: rclpy context (default: the global one).
        start_parameter_services: keep True so the controller can set ``tau_exit``.
        tag_auth: the run's tag key: each tag carries its MAC (None: ``mac`` all zeros).
        type_description_service: start rclpy's ``~/get_type_description`` service (default False;
            True only to measure what it costs).
        tag_qos_depth: history depth of the tag publisher.
        apply_tau_exit: ``f(index, value)`` called with an accepted tau_exit (s) instead of
            ``swarm.set_tau_exit(index, value)`` (the emulator defers the exit-time draw to its next step).
        tag_topic: the topic of its tags (``ROS.tag_topic``, or its shard's: ``protocol/tag_shards.py``).

    Attributes:
        index: agent id.
        tags_published: tags this node has published.
    """

    def __init__(self, swarm: Swarm, index: int, *, context: Context | None = None,
                 start_parameter_services: bool = True,
                 tag_qos_depth: int = ROS.tag_qos_depth,
                 apply_tau_exit: Callable[[int, float], None] | None = None,
                 type_description_service: bool = False, tag_auth: TagAuth | None = None,
                 tag_topic: str = ROS.tag_topic) -> None:
        if not 0 <= int(index) < swarm.n:
            raise ValueError(f"biobot index {index} outside the swarm of {swarm.n}")
        # use_global_arguments=False: the process's command-line parameters (the emulator's
        # tau_exit, use_sim_time, ...) must not leak into 250 biobots.
        super().__init__(biobot_name(int(index)), context=context, enable_rosout=False,
                         start_parameter_services=start_parameter_services, use_global_arguments=False,
                         parameter_overrides=[Parameter(START_TYPE_DESCRIPTION_SERVICE_PARAM,
                                                        value=bool(type_description_service))])
        self.index = int(index)
        self.swarm = swarm
        self._apply_tau_exit = apply_tau_exit
        self._auth = tag_auth
        self.tags_published = 0
        self.declare_parameter(
            "tau_exit", float(swarm.tau_exit[self.index]),
            ParameterDescriptor(
                name="tau_exit", type=ParameterType.PARAMETER_DOUBLE, description=TAU_EXIT_DESCRIPTION,
                additional_constraints="a number of seconds >= 0 or inf; integers are accepted"))
        self.add_pre_set_parameters_callback(self._coerce_int)
        self.add_on_set_parameters_callback(self._validate)
        self.add_post_set_parameters_callback(self._apply)
        self._pub = self.create_publisher(EncounterTag, tag_topic, tag_qos(tag_qos_depth))

    # ------------------------------------------------------------ parameters
    @staticmethod
    def _coerce_int(params: list[Parameter]) -> list[Parameter]:
        """Turn an integer ``tau_exit`` into a double before rclpy's type check."""
        out = []
        for p in params:
            if p.name == "tau_exit" and p.type_ == Parameter.Type.INTEGER:
                p = Parameter("tau_exit", Parameter.Type.DOUBLE, float(p.value))
            out.append(p)
        return out

    def _validate(self, params: list[Parameter]) -> SetParametersResult:
        for p in params:
            if p.name != "tau_exit":
                continue
            try:
                validate_tau_exit(p.value)
            except ValueError as exc:
                return SetParametersResult(successful=False, reason=f"{self.get_name()}: {exc}")
        return SetParametersResult(successful=True)

    def _apply(self, params: list[Parameter]) -> None:
        for p in params:
            if p.name == "tau_exit":
                if self._apply_tau_exit is not None:
                    self._apply_tau_exit(self.index, validate_tau_exit(p.value))
                else:
                    self.swarm.set_tau_exit(self.index, p.value)

    @property
    def tau_exit(self) -> float:
        """This agent's current tau_exit in the swarm, s."""
        return float(self.swarm.tau_exit[self.index])

    # ------------------------------------------------------------------ tags
    @property
    def tag_publisher(self):
        """The tag publisher (e.g. to wait for matched subscriptions)."""
        return self._pub

    def publish_tags(self, t_ns: int, observed: Sequence[int]) -> int:
        """Publish one tag per agent in ``observed`` met at sim time ``t_ns`` (ns); returns how many."""
        stamp = ns_to_time(t_ns)  # refuses a negative time
        sec, nanosec = stamp.sec, stamp.nanosec
        auth, me = self._auth, self.index
        n = 0
        for other in observed:
            other = int(other)
            mac = ZERO_MAC if auth is None else auth.mac(sec, nanosec, me, other)
            # the CDR bytes, published as they are (protocol/tag_cdr.py: 8-17 us a tag less than a message object)
            self._pub.publish(encode_tag(sec, nanosec, me, other, mac))
            n += 1
        self.tags_published += n
        return n


def main(args=None) -> int:
    """Run one biobot of a one-agent swarm on d1 (parameter ``tau_exit`` settable; no encounters)."""
    import rclpy
    from rclpy.executors import ExternalShutdownException

    from swarm_topo_ros.sim.arena import load_arena

    rclpy.init(args=args)
    node = BiobotNode(Swarm(load_arena("d1"), 1), 0)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
