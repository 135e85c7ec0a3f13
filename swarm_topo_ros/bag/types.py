"""Message types of the bags: definitions and RIHS01 hashes as rosbag2 stores them (pure, no rclpy).

rosbag2 (Jazzy) stores, per topic, the type name, the RIHS01 type description
hash (``metadata.yaml`` ``type_description_hash`` and the MCAP channel's
``topic_type_hash``) and, in the MCAP schema, the *complete* message
definition in ``ros2msg`` encoding: the ``.msg`` file of the type verbatim,
then each dependency's ``.msg`` verbatim after a two-line delimiter (80 ``=``
and ``MSG: pkg/Type``), depth first, each dependency once
(rosbag2_cpp ``LocalMessageDefinitionSource``).  This module builds exactly
that text from the ``.msg`` files of the installed packages and registers
the types in a ``rosbags`` typestore (Jazzy store + ``swarm_topo_msgs``).

Where the ``.msg`` files are looked for, in order, per package:
``$AMENT_PREFIX_PATH/*/share/PKG/msg``, the prefix of the package's Python
module (``<prefix>/lib/pythonX.Y/site-packages/PKG`` -> ``<prefix>/share/PKG``),
``sys.prefix/share/PKG``, and for ``swarm_topo_msgs`` the source tree's
``msg_defs/msg``.  The hash is read from the ``.json`` type description
rosidl installs beside the ``.msg`` (``type_hashes``) when present, else
computed by rosbags (which gives the same value; checked in the tests).
"""
from __future__ import annotations

import functools
import importlib.util
import json
import os
import re
import sys
from pathlib import Path

__all__ = [
    "TAG_TYPE", "STATUS_TYPE", "PHASE_TYPE", "BARCODE_TYPE", "CLOCK_TYPE", "POSES_TYPE", "MARKERS_TYPE",
    "STRING_TYPE", "OWN_PACKAGE",
    "TypeNotFoundError", "msg_share_dir", "message_definition", "type_hash", "typestore",
]

OWN_PACKAGE = "swarm_topo_msgs"
TAG_TYPE = "swarm_topo_msgs/msg/EncounterTag"
STATUS_TYPE = "swarm_topo_msgs/msg/SwarmStatus"
PHASE_TYPE = "swarm_topo_msgs/msg/ControllerPhase"
BARCODE_TYPE = "swarm_topo_msgs/msg/Barcode"
CLOCK_TYPE = "rosgraph_msgs/msg/Clock"
#: The evaluation-only ground truth (recorded with the recorder's ``ground_truth``): positions,
#: the viewer's markers, the arena's GeoJSON.
POSES_TYPE = "geometry_msgs/msg/PoseArray"
MARKERS_TYPE = "visualization_msgs/msg/MarkerArray"
STRING_TYPE = "std_msgs/msg/String"

DELIMITER = "=" * 80
_PRIMITIVES = {"bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
               "int32", "uint32", "int64", "uint64", "string", "wstring"}
# the type of each field line: "pkg/Type[] name", "Type name", "string<=5 name", "uint8[3] x"
_FIELD_TYPE = re.compile(r"^\s*([A-Za-z][A-Za-z0-9_/]*)(?:<=\d+)?(?:\[[^\]]*\])?\s+[A-Za-z]", re.MULTILINE)

_SOURCE_MSG_DIR = Path(__file__).resolve().parents[2] / "msg_defs" / "msg"


class TypeNotFoundError(LookupError):
    """No ``.msg`` definition was found for a type (names the places searched)."""


def _split(type_name: str) -> tuple[str, str, str]:
    parts = type_name.split("/")
    if len(parts) == 2:
        return parts[0], "msg", parts[1]
    if len(parts) == 3:
        return parts[0], parts[1], parts[2]
    raise TypeNotFoundError(f"type name {type_name!r} is not 'pkg/Type' or 'pkg/msg/Type'")


def _candidate_share_dirs(package: str) -> list[Path]:
    dirs: list[Path] = []
    for prefix in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep):
        if prefix:
            dirs.append(Path(prefix) / "share" / package)
    try:
        spec = importlib.util.find_spec(package)
    except (ImportError, ValueError):
        spec = None
    if spec is not None and spec.origin:
        mod = Path(spec.origin).resolve().parent  # <prefix>/lib/pythonX.Y/site-packages/PKG
        if len(mod.parents) > 3:
            dirs.append(mod.parents[3] / "share" / package)
    dirs.append(Path(sys.prefix) / "share" / package)
    return dirs


@functools.cache
def msg_share_dir(package: str, namespace: str = "msg") -> Path:
    """The directory holding ``package``'s ``.msg`` files (see the module docstring for the search)."""
    tried = []
    for d in _candidate_share_dirs(package):
        cand = d / namespace
        tried.append(str(cand))
        if cand.is_dir() and any(cand.glob("*.msg")):
            return cand
    if package == OWN_PACKAGE and _SOURCE_MSG_DIR.is_dir():
        return _SOURCE_MSG_DIR
    raise TypeNotFoundError(f"no .msg files of package {package!r}; looked in: {', '.join(tried) or '(nothing)'}")


def _msg_file(type_name: str) -> Path:
    package, namespace, name = _split(type_name)
    path = msg_share_dir(package, namespace) / f"{name}.msg"
    if not path.is_file():
        raise TypeNotFoundError(f"{type_name}: no {path}")
    return path


def _dependencies(text: str, package: str) -> list[str]:
    """Non-primitive field types of a .msg text, sorted, as rosbag2 names them (``pkg/Type``)."""
    deps = set()
    for line in text.splitlines():
        m = _FIELD_TYPE.match(line.split("#", 1)[0])
        if not m or m.group(1) in _PRIMITIVES:
            continue
        typ = m.group(1)
        deps.add(typ if "/" in typ else f"{package}/{typ}")
    return sorted(deps)


@functools.cache
def message_definition(type_name: str) -> str:
    """The complete ``ros2msg`` definition of ``type_name`` as rosbag2 writes it into a bag."""
    seen: set[str] = set()

    def full(name: str) -> str:
        package = _split(name)[0]
        text = _msg_file(name).read_text()
        out = text
        for dep in _dependencies(text, package):
            key = "/".join((_split(dep)[0], _split(dep)[2]))
            if key in seen:
                continue
            seen.add(key)
            out += f"\n{DELIMITER}\nMSG: {dep}\n" + full(dep)
        return out

    return full(type_name)


def _json_hash(type_name: str) -> str | None:
    try:
        path = _msg_file(type_name).with_suffix(".json")
        data = json.loads(path.read_text())
    except (TypeNotFoundError, OSError, ValueError):
        return None
    full = "/".join(_split(type_name))
    for entry in data.get("type_hashes", []):
        if entry.get("type_name") == full:
            return str(entry["hash_string"])
    return None


@functools.cache
def typestore():
    """A rosbags typestore: the Jazzy store plus every ``swarm_topo_msgs`` message (from its .msg files)."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for path in sorted(msg_share_dir(OWN_PACKAGE).glob("*.msg")):
        types.update(get_types_from_msg(path.read_text(), f"{OWN_PACKAGE}/msg/{path.stem}"))
    store.register(types)
    return store


@functools.cache
def type_hash(type_name: str) -> str:
    """RIHS01 hash of ``type_name`` (``pkg/msg/Type``): rosidl's .json if installed, else rosbags'."""
    return _json_hash(type_name) or typestore().hash_rihs01(type_name)
