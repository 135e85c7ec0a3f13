"""The adaptive controller's ``adaptive.<field>`` parameters: one read-only parameter per field of
:class:`~swarm_topo_ros.control.adaptive.AdaptiveParams`, typed from its default (the tuple ``sequence``
is a string array; dynamic typing, so ``adaptive.min_phase:=20``, an integer, is fine for a float field).
"""
from __future__ import annotations

import dataclasses

from rclpy.node import Node

from swarm_topo_ros.control.adaptive import AdaptiveParams
from swarm_topo_ros.nodes.params import read_only

__all__ = ["PREFIX", "declare_adaptive_params"]

PREFIX = "adaptive."


def _field_default(f: dataclasses.Field):
    if f.default is not dataclasses.MISSING:
        return f.default
    if f.default_factory is not dataclasses.MISSING:
        return f.default_factory()
    raise ValueError(f"AdaptiveParams.{f.name} has no default")


def _coerce(name: str, default, value):
    """``value`` (a ROS parameter value) as the type of the field's ``default``; ValueError naming ``name``."""
    try:
        if isinstance(default, bool):
            if not isinstance(value, bool):
                raise TypeError
            return value
        if isinstance(default, int):
            if isinstance(value, bool) or not float(value).is_integer():
                raise TypeError
            return int(value)
        if isinstance(default, float):
            if isinstance(value, (bool, str)):
                raise TypeError
            return float(value)
        if isinstance(default, tuple):
            if isinstance(value, str) or not all(isinstance(v, str) for v in value):
                raise TypeError
            return tuple(value)
        if isinstance(default, str):
            if not isinstance(value, str):
                raise TypeError
            return value
    except (TypeError, ValueError):
        pass
    else:
        raise ValueError(f"parameter {PREFIX}{name}: unsupported field type {type(default).__name__}")
    raise ValueError(f"parameter {PREFIX}{name}: expected {type(default).__name__} like {default!r}, got {value!r}")


def declare_adaptive_params(node: Node) -> AdaptiveParams:
    """Declare one read-only parameter ``adaptive.<field>`` per field of ``AdaptiveParams``; return their values."""
    values = {}
    for f in dataclasses.fields(AdaptiveParams):
        default = _field_default(f)
        ros_default = list(default) if isinstance(default, tuple) else default
        # dynamic typing: ``adaptive.min_phase:=20`` (an integer) is fine for a float field
        desc = read_only(f"AdaptiveParams.{f.name} (default {default!r})", dynamic_typing=True)
        value = node.declare_parameter(PREFIX + f.name, ros_default, desc).value
        values[f.name] = _coerce(f.name, default, value)
    return AdaptiveParams(**values)
