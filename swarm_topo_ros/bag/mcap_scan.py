"""A forgiving linear scan of an MCAP file (pure Python, no rclpy).

rosbags' MCAP reader needs the footer and summary an MCAP gets when its
writer closes it.  A recorder killed with SIGKILL leaves neither, and no
``metadata.yaml``.  :func:`scan` reads such a file from the start, record by
record (the MCAP spec's data section: Header, Schema, Channel, Message,
Chunk, MessageIndex, ...), descends into chunks (uncompressed, zstd or lz4)
and stops at the first record that is cut off.  Everything before it is
returned; what was lost is said in :attr:`McapScan.problems`.

Record layout (MCAP spec): opcode u8, content length u64, content; little
endian; a string is u32 length + UTF-8; a byte array u32 (or u64 in a chunk)
length + bytes; a map u32 byte length + key/value strings.
"""
from __future__ import annotations

import struct
from dataclasses import dataclass, field
from pathlib import Path

__all__ = ["MAGIC", "McapSchema", "McapChannel", "McapMessage", "McapScan", "McapScanError", "scan"]

MAGIC = b"\x89MCAP0\r\n"
OP_HEADER, OP_FOOTER, OP_SCHEMA, OP_CHANNEL, OP_MESSAGE, OP_CHUNK = 0x01, 0x02, 0x03, 0x04, 0x05, 0x06
OP_DATA_END = 0x0F

_U16 = struct.Struct("<H")
_U32 = struct.Struct("<I")
_U64 = struct.Struct("<Q")
_MSG_HEAD = struct.Struct("<HIQQ")  # channel id, sequence, log time, publish time
_CHUNK_HEAD = struct.Struct("<QQQI")  # start, end, uncompressed size, uncompressed crc


class McapScanError(ValueError):
    """The file is not an MCAP file at all (bad magic or header)."""


@dataclass(frozen=True)
class McapSchema:
    id: int
    name: str
    encoding: str
    data: bytes


@dataclass(frozen=True)
class McapChannel:
    id: int
    schema_id: int
    topic: str
    message_encoding: str
    metadata: dict[str, str]


@dataclass(frozen=True)
class McapMessage:
    channel_id: int
    sequence: int
    log_time: int  # ns
    publish_time: int  # ns
    data: bytes


@dataclass
class McapScan:
    """What a scan found.

    Attributes:
        profile, library: from the Header record.
        schemas, channels: by id.
        messages: in file order.
        complete: True if the data section ended properly (DataEnd or Footer reached).
        has_footer: True if the file ends with a Footer and the closing magic.
        problems: what stopped the scan early, if anything.
        bytes_read: bytes of the file accounted for by complete records.
    """

    path: Path
    profile: str = ""
    library: str = ""
    schemas: dict[int, McapSchema] = field(default_factory=dict)
    channels: dict[int, McapChannel] = field(default_factory=dict)
    messages: list[McapMessage] = field(default_factory=list)
    complete: bool = False
    has_footer: bool = False
    problems: list[str] = field(default_factory=list)
    bytes_read: int = 0


def _string(buf: bytes, pos: int) -> tuple[str, int]:
    (n,) = _U32.unpack_from(buf, pos)
    pos += 4
    if pos + n > len(buf):
        raise IndexError("string runs past its record")
    return bytes(buf[pos:pos + n]).decode("utf-8"), pos + n


def _map(buf: bytes, pos: int) -> tuple[dict[str, str], int]:
    (n,) = _U32.unpack_from(buf, pos)
    pos += 4
    end = pos + n
    out = {}
    while pos < end:
        k, pos = _string(buf, pos)
        v, pos = _string(buf, pos)
        out[k] = v
    return out, end


def _decompress(kind: str, data: bytes, size: int) -> bytes:
    if kind == "":
        return data
    if kind == "zstd":
        try:
            from compression import zstd  # Python >= 3.14
        except ImportError:
            from backports import zstd  # shipped with rosbags
        return zstd.decompress(data)
    if kind == "lz4":
        import lz4.frame  # optional

        return lz4.frame.decompress(data)
    raise ValueError(f"unsupported chunk compression {kind!r}")


def _records(scan: McapScan, buf, start: int, end: int, in_chunk: bool) -> tuple[int, bool]:
    """Parse records in ``buf[start:end]``; returns (position reached, data section finished)."""
    pos = start
    while pos < end:
        if pos + 9 > end:
            scan.problems.append(f"record header cut off at byte {pos}")
            return pos, False
        op = buf[pos]
        (length,) = _U64.unpack_from(buf, pos + 1)
        body = pos + 9
        if body + length > end:
            scan.problems.append(f"record 0x{op:02x} at byte {pos} cut off ({end - body} of {length} bytes)")
            return pos, False
        rec = buf[body:body + length]
        try:
            if op == OP_MESSAGE:
                cid, seq, log, pub = _MSG_HEAD.unpack_from(rec, 0)
                scan.messages.append(McapMessage(cid, seq, log, pub, bytes(rec[_MSG_HEAD.size:])))
            elif op == OP_SCHEMA:
                (sid,) = _U16.unpack_from(rec, 0)
                name, p = _string(rec, 2)
                enc, p = _string(rec, p)
                (n,) = _U32.unpack_from(rec, p)
                scan.schemas[sid] = McapSchema(sid, name, enc, bytes(rec[p + 4:p + 4 + n]))
            elif op == OP_CHANNEL:
                cid, sid = struct.unpack_from("<HH", rec, 0)
                topic, p = _string(rec, 4)
                enc, p = _string(rec, p)
                meta, p = _map(rec, p)
                scan.channels[cid] = McapChannel(cid, sid, topic, enc, meta)
            elif op == OP_CHUNK and not in_chunk:
                _s, _e, usize, _crc = _CHUNK_HEAD.unpack_from(rec, 0)
                comp, p = _string(rec, _CHUNK_HEAD.size)
                (n,) = _U64.unpack_from(rec, p)
                inner = _decompress(comp, bytes(rec[p + 8:p + 8 + n]), usize)
                n_problems = len(scan.problems)
                _records(scan, inner, 0, len(inner), True)
                if len(scan.problems) > n_problems:
                    scan.problems[-1] = f"chunk at byte {pos}: {scan.problems[-1]}"
            elif op == OP_HEADER and not in_chunk:
                scan.profile, p = _string(rec, 0)
                scan.library, p = _string(rec, p)
            elif op in (OP_DATA_END, OP_FOOTER) and not in_chunk:
                return body + length, True
            # other records (indexes, attachments, metadata, statistics) carry nothing we need
        except (IndexError, struct.error, UnicodeDecodeError, ValueError) as exc:
            scan.problems.append(f"record 0x{op:02x} at byte {pos} is malformed: {exc}")
            return pos, False
        pos = body + length
    return pos, in_chunk


def scan(path: str | Path) -> McapScan:
    """Scan ``path`` (an ``.mcap`` file) as far as it is intact; see :class:`McapScan`.

    Raises:
        McapScanError: not an MCAP file (wrong magic), or empty.
    """
    path = Path(path)
    buf = path.read_bytes()
    out = McapScan(path=path)
    if len(buf) < len(MAGIC) or buf[:len(MAGIC)] != MAGIC:
        raise McapScanError(f"{path}: not an MCAP file ({len(buf)} bytes, no MCAP magic at the start)")
    out.has_footer = len(buf) >= len(MAGIC) + 37 and buf[-8:] == MAGIC and buf[-37] == OP_FOOTER
    pos, done = _records(out, memoryview(buf), len(MAGIC), len(buf), False)
    out.bytes_read = pos
    out.complete = done
    if not done and not out.problems:
        out.problems.append("the file ends without a DataEnd record (writer did not close it)")
    return out
