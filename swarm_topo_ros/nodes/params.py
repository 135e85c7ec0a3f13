"""Parameter helpers shared by the nodes: read-only descriptors, ``use_sim_time`` fixed after start-up,
no publishing into a closed context.

Every parameter of the emulator, the base station and the controllers is
declared read-only; ``use_sim_time`` is declared by rclpy itself (writable),
so :func:`freeze_use_sim_time` adds a parameter callback that refuses any
change of it once the node is built: a clock switching between wall and sim
time mid-run would mix the two time bases in the barcodes' windows and the
controller's phase ends.
"""
from __future__ import annotations

from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.node import Node
from rclpy.publisher import Publisher

from swarm_topo_ros.protocol.tag_auth import TagAuth, TagKeyError

USE_SIM_TIME = "use_sim_time"


def read_only(description: str, *, dynamic_typing: bool = False) -> ParameterDescriptor:
    """The descriptor of a parameter fixed at start-up (``ros2 param set`` is refused with rclpy's reason).

    ``dynamic_typing``: accept any type (the node coerces and validates it itself).
    """
    return ParameterDescriptor(description=description, read_only=True, dynamic_typing=dynamic_typing)


def tag_key(path: str) -> TagAuth | None:
    """The authenticator of parameter ``tag_key_file`` (None for ""); ``ValueError`` naming the parameter."""
    if not path:
        return None
    try:
        return TagAuth.from_file(path)
    except TagKeyError as exc:
        raise ValueError(f"parameter tag_key_file: {exc}") from None


def freeze_use_sim_time(node: Node) -> None:
    """Refuse every later change of ``node``'s ``use_sim_time`` (setting its current value is accepted).

    Call at the end of the node's ``__init__``.  The callback runs before
    rclpy's own time-source callback, so a refused change has no effect.
    """
    fixed = bool(node.get_parameter(USE_SIM_TIME).value)

    def refuse(params) -> SetParametersResult:
        for p in params:
            if p.name == USE_SIM_TIME and p.value != fixed:
                return SetParametersResult(
                    successful=False,
                    reason=f"{USE_SIM_TIME} is fixed at start-up ({str(fixed).lower()}): switching the clock "
                           f"mid-run would mix wall and sim time; restart {node.get_name()} with "
                           f"-p {USE_SIM_TIME}:={str(not fixed).lower()} instead")
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(refuse)


def publish_unless_shut_down(node: Node, publisher: Publisher, msg: object) -> bool:
    """Publish ``msg`` unless ``node``'s context is shut down (True if published).

    For publishers used outside the executor (a worker thread): the context
    may be shut down between the check and the call, so an error from a
    closed context is taken as "not published" too; any other error is raised.
    """
    if not node.context.ok():
        return False
    try:
        publisher.publish(msg)
    except Exception:
        if node.context.ok():
            raise
        return False
    return True
