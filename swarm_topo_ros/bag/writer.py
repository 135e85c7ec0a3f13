"""Writing rosbag2 directories (metadata.yaml + one MCAP file), pure, no rclpy.

Built on ``rosbags.rosbag2.Writer(path, version=9, storage_plugin=MCAP)``
(rosbag2 format version 9 = Jazzy), with three additions so the bag is what
``ros2 bag record`` (MCAP storage, the Jazzy default) leaves:

- each MCAP channel carries ``offered_qos_profiles`` *and* ``topic_type_hash``
  (the RIHS01 hash; rosbag2's MCAP plugin writes both, and ``ros2 bag
  reindex`` reads the hash from there);
- the schema is the complete ``ros2msg`` definition built from the installed
  ``.msg`` files (:func:`~swarm_topo_ros.bag.types.message_definition`);
- ``metadata.yaml`` says ``ros_distro: jazzy`` (``$ROS_DISTRO`` if set);
- CRC-32 checksums: each chunk's ``uncompressed_crc`` as the chunk is
  written, the data section's and the summary's when the file is closed
  (:func:`~swarm_topo_ros.bag.mcap_scan.seal_checksums`); rosbags writes 0.

:meth:`BagWriter.flush` closes the pending MCAP chunk and hands it to the
OS: after a SIGKILL, everything up to the last flush is in the file and
:func:`swarm_topo_ros.bag.repair.repair_bag` recovers it.
"""
from __future__ import annotations

import os
import struct
from binascii import crc32
from collections.abc import Iterable, Sequence
from io import BytesIO
from pathlib import Path
from typing import Any

import yaml

from .types import message_definition, type_hash

__all__ = ["BagWriter", "BagWriteError", "write_metadata", "build_metadata", "ROSBAG2_VERSION"]

_U32 = struct.Struct("<I")

#: rosbag2 metadata version of Jazzy.
ROSBAG2_VERSION = 9


class BagWriteError(RuntimeError):
    """The bag cannot be written (e.g. the directory exists already)."""


def _mcap_storage_class():
    from rosbags.rosbag2.storage_mcap import Channel, McapWriter, write_channel, write_string

    from .mcap_scan import seal_checksums

    class _McapWriter(McapWriter):
        """rosbags' MCAP writer + ``topic_type_hash`` channel metadata + explicit flush."""

        def add_connection(self, connection, offered_qos_profiles: str) -> None:
            meta = BytesIO()
            write_string(meta, "offered_qos_profiles")
            write_string(meta, offered_qos_profiles)
            write_string(meta, "topic_type_hash")
            write_string(meta, connection.digest)
            self.channels.append(Channel(connection.id, connection.msgtype, connection.topic,
                                         connection.ext.serialization_format, meta.getvalue()))
            self.channel_stats[connection.id] = 0
            write_channel(self.chunk.bio, self.channels[-1], self.schemas)

        def close_chunk(self) -> None:
            # rosbags writes the chunk's uncompressed CRC as 0 ("not computed"): put the real one in
            crc = crc32(self.chunk.bio.getbuffer())
            start = self.bio.tell()
            super().close_chunk()
            end = self.bio.tell()
            self.bio.seek(start + 9 + 24)  # opcode, length; message start, end times, uncompressed size
            self.bio.write(_U32.pack(crc))
            self.bio.seek(end)

        def close(self, version: int, metadata: str) -> None:
            super().close(version, metadata)
            seal_checksums(self.path)

        def flush(self) -> None:
            if self.chunk.bio.tell():
                self.close_chunk()
            self.bio.flush()

    return _McapWriter


def _writer_class():
    from rosbags.rosbag2 import StoragePlugin, Writer

    class _Writer(Writer):
        STORAGE_PLUGINS = {**Writer.STORAGE_PLUGINS, StoragePlugin.MCAP: _mcap_storage_class()}

    return _Writer


def build_metadata(*, storage_file: str, topics: Sequence[dict], start_ns: int, end_ns: int,
                   custom_data: dict[str, str] | None = None) -> dict:
    """The ``rosbag2_bagfile_information`` document (version 9) of a one-file MCAP bag.

    Args:
        storage_file: file name of the MCAP inside the bag directory.
        topics: per topic ``name``, ``type``, ``type_description_hash``,
            ``offered_qos_profiles`` (list of v9 QoS dicts), ``message_count``
            and optionally ``serialization_format`` (default cdr).
        start_ns, end_ns: first and last log time, ns (ignored when no message).
    """
    count = int(sum(int(t["message_count"]) for t in topics))
    start = int(start_ns) if count else 0
    duration = max(0, int(end_ns) - int(start_ns)) if count else 0
    return {
        "rosbag2_bagfile_information": {
            "version": ROSBAG2_VERSION,
            "storage_identifier": "mcap",
            "duration": {"nanoseconds": duration},
            "starting_time": {"nanoseconds_since_epoch": start},
            "message_count": count,
            "topics_with_message_count": [
                {"topic_metadata": {"name": t["name"], "type": t["type"],
                                    "serialization_format": t.get("serialization_format", "cdr"),
                                    "offered_qos_profiles": list(t.get("offered_qos_profiles") or []),
                                    "type_description_hash": t["type_description_hash"]},
                 "message_count": int(t["message_count"])}
                for t in topics
            ],
            "compression_format": "",
            "compression_mode": "",
            "relative_file_paths": [storage_file],
            "files": [{"path": storage_file, "starting_time": {"nanoseconds_since_epoch": start},
                       "duration": {"nanoseconds": duration}, "message_count": count}],
            "custom_data": dict(custom_data or {}),
            "ros_distro": os.environ.get("ROS_DISTRO") or "jazzy",
        }
    }


def write_metadata(bag_dir: str | Path, metadata: dict) -> Path:
    """Write ``bag_dir/metadata.yaml`` atomically (temp file + rename)."""
    path = Path(bag_dir) / "metadata.yaml"
    tmp = path.with_suffix(".yaml.tmp")
    tmp.write_text(yaml.safe_dump(metadata, sort_keys=False, default_flow_style=False))
    os.replace(tmp, path)
    return path


def _qos_dicts(qos) -> list[dict]:
    from rosbags.rosbag2.metadata import dump_qos_v9

    return [dict(d) for d in dump_qos_v9(list(qos))]


class BagWriter:
    """A rosbag2 bag being written: ``open()``, ``add_topic()``, ``write()``, ``flush()``, ``close()``.

    Args:
        path: the bag directory (must not exist; created with parents).
        custom_data: string key/values for ``metadata.yaml`` ``custom_data``.

    Attributes:
        counts: messages written per topic.
        start_ns, end_ns: first and last log time written, ns.
    """

    def __init__(self, path: str | Path, *, custom_data: dict[str, str] | None = None) -> None:
        from rosbags.rosbag2 import StoragePlugin

        self.path = Path(path)
        if self.path.exists():
            raise BagWriteError(f"{self.path} exists already; a bag is never overwritten (choose a new path)")
        self._w = _writer_class()(self.path, version=ROSBAG2_VERSION, storage_plugin=StoragePlugin.MCAP)
        self.custom_data = {str(k): str(v) for k, v in (custom_data or {}).items()}
        self._conns: dict[str, Any] = {}
        self._qos: dict[str, list[dict]] = {}
        self.counts: dict[str, int] = {}
        self.start_ns: int | None = None
        self.end_ns: int | None = None
        self._open = False

    def open(self) -> BagWriter:
        try:
            self._w.open()
        except Exception as exc:
            raise BagWriteError(f"cannot create bag {self.path}: {exc}") from exc
        self._open = True
        return self

    def __enter__(self) -> BagWriter:
        return self.open() if not self._open else self

    def __exit__(self, *exc) -> None:
        self.close()

    @property
    def storage_file(self) -> Path:
        return self.path / f"{self.path.name}.mcap"

    def has_topic(self, topic: str) -> bool:
        return topic in self._conns

    def add_topic(self, topic: str, msgtype: str, *, offered_qos: Iterable = (), msgdef: str | None = None,
                  rihs01: str | None = None, serialization_format: str = "cdr") -> None:
        """Register ``topic`` of ``msgtype`` (``pkg/msg/Type``).

        ``offered_qos``: rosbags ``Qos`` objects (what the publishers offer).
        ``msgdef`` / ``rihs01`` default to the installed definition and hash.
        """
        if topic in self._conns:
            raise BagWriteError(f"topic {topic} is already in the bag")
        qos = list(offered_qos)
        self._conns[topic] = self._w.add_connection(
            topic, msgtype, msgdef=msgdef if msgdef is not None else message_definition(msgtype),
            rihs01=rihs01 or type_hash(msgtype), serialization_format=serialization_format,
            offered_qos_profiles=qos)
        self._qos[topic] = _qos_dicts(qos)
        self.counts[topic] = 0

    def write(self, topic: str, log_time_ns: int, data: bytes) -> None:
        """Append one serialized (CDR) message of ``topic`` with log time ``log_time_ns``."""
        self._w.write(self._conns[topic], int(log_time_ns), data)
        self.counts[topic] += 1
        t = int(log_time_ns)
        self.start_ns = t if self.start_ns is None else min(self.start_ns, t)
        self.end_ns = t if self.end_ns is None else max(self.end_ns, t)

    def flush(self) -> None:
        """Put every message written so far into the file (survives a SIGKILL of this process)."""
        if self._open and self._w.storage is not None:
            self._w.storage.flush()

    def metadata(self) -> dict:
        topics = [{"name": c.topic, "type": c.msgtype, "type_description_hash": c.digest,
                   "serialization_format": c.ext.serialization_format,
                   "offered_qos_profiles": self._qos[c.topic], "message_count": self.counts[c.topic]}
                  for c in self._conns.values()]
        return build_metadata(storage_file=self.storage_file.name, topics=topics,
                              start_ns=self.start_ns or 0, end_ns=self.end_ns or 0, custom_data=self.custom_data)

    def close(self) -> Path:
        """Finish the MCAP (summary, footer) and write ``metadata.yaml``; returns the bag directory."""
        if not self._open:
            return self.path
        self._open = False
        self._w.close()
        write_metadata(self.path, self.metadata())
        return self.path
