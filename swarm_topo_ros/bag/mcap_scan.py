"""A forgiving linear scan of an MCAP file (pure Python, no rclpy).

rosbags' MCAP reader needs the footer and summary an MCAP gets when its
writer closes it.  A recorder killed with SIGKILL leaves neither, and no
``metadata.yaml``.  :func:`scan` reads such a file from the start, record by
record (the MCAP spec's data section: Header, Schema, Channel, Message,
Chunk, MessageIndex, ...), descends into chunks (uncompressed, zstd or lz4)
and stops at the first record that is cut off.  Everything before it is
returned; what was lost is said in :attr:`McapScan.problems`.

Checksums (CRC-32, as ``ros2 bag record``'s MCAP storage writes them and
:mod:`.writer` now does): a chunk whose records do not match its
``uncompressed_crc`` (or do not decompress) is named and its messages are
dropped (the scan goes on with the next record), and a DataEnd whose
``data_section_crc`` does not match the bytes before it is named.  A
checksum of 0 means "not written" (older bags of this project, rosbags' own
writer) and is not checked.  In a checksummed file, damage to the framing
itself (a record's length) does not end the scan: it resumes at the next
chunk whose checksum holds (:func:`_resync`; a false match would need a
CRC-32 collision on a chunk that also parses), and says which bytes it skipped.

Record layout (MCAP spec): opcode u8, content length u64, content; little
endian; a string is u32 length + UTF-8; a byte array u32 (or u64 in a chunk)
length + bytes; a map u32 byte length + key/value strings.
"""
from __future__ import annotations

import struct
from binascii import crc32
from dataclasses import dataclass, field
from pathlib import Path

__all__ = ["MAGIC", "McapSchema", "McapChannel", "McapMessage", "McapScan", "McapScanError", "scan", "seal_checksums"]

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
        chunks: chunk records read; ``bad_chunks`` of them failed their checksum (messages dropped).
        checksummed: True if the file carries checksums (a chunk or the data section has a nonzero CRC).
        damaged: True if a checksum failed (a chunk's or the data section's).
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
    chunks: int = 0
    bad_chunks: int = 0
    checksummed: bool = False
    damaged: bool = False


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


def _intact_chunk(buf, pos: int, end: int) -> bool:
    """Whether a chunk record starts at ``pos`` whose content parses and whose nonzero checksum holds."""
    if buf[pos] != OP_CHUNK or pos + 9 + _CHUNK_HEAD.size + 12 > end:
        return False
    (length,) = _U64.unpack_from(buf, pos + 1)
    body = pos + 9
    if body + length > end:
        return False
    try:
        t0, t1, usize, crc = _CHUNK_HEAD.unpack_from(buf, body)
        if not crc or t0 > t1 or usize > length * 1024 + 1024:
            return False
        comp, p = _string(buf, body + _CHUNK_HEAD.size)
        if comp not in ("", "zstd", "lz4"):
            return False
        (n,) = _U64.unpack_from(buf, p)
        if p + 8 + n > body + length:
            return False
        return crc32(_decompress(comp, bytes(buf[p + 8:p + 8 + n]), usize)) == crc
    except Exception:  # any failure to parse means "not an intact chunk here"
        return False


def _resync(buf, start: int, end: int) -> int | None:
    """Offset of the next intact chunk record after ``start`` (None if there is none)."""
    data = bytes(buf)
    pos = data.find(OP_CHUNK.to_bytes(1, "little"), start + 1, end)
    while pos != -1:
        if _intact_chunk(data, pos, end):
            return pos
        pos = data.find(OP_CHUNK.to_bytes(1, "little"), pos + 1, end)
    return None


def _skip_damage(scan: McapScan, buf, pos: int, end: int, what: str) -> int | None:
    """In a checksummed file, the offset of the next intact chunk after damaged framing at ``pos`` (the
    skipped bytes named in the problems, ``what`` said of the damage), else None."""
    nxt = _resync(buf, pos, end) if scan.checksummed else None
    if nxt is not None:
        scan.damaged = True
        scan.problems.append(f"bytes {pos}-{nxt} are damaged ({what}): skipped to the next intact chunk")
    return nxt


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
            what = f"a record's length, 0x{op:02x} at byte {pos}, runs past the file"
            if not in_chunk and (nxt := _skip_damage(scan, buf, pos, end, what)) is not None:
                pos = nxt
                continue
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
                t0, t1, usize, crc = _CHUNK_HEAD.unpack_from(rec, 0)
                comp, p = _string(rec, _CHUNK_HEAD.size)
                (n,) = _U64.unpack_from(rec, p)
                scan.chunks += 1
                scan.checksummed |= crc != 0
                try:
                    inner = _decompress(comp, bytes(rec[p + 8:p + 8 + n]), usize)
                except Exception:  # damaged compressed data: a bad chunk, like a failed CRC
                    if not crc:
                        raise
                    inner = b""
                if crc and crc32(inner) != crc:
                    scan.bad_chunks += 1
                    scan.damaged = True
                    scan.problems.append(
                        f"chunk {scan.chunks} at byte {pos} (log time {t0 / 1e9:.3f}-{t1 / 1e9:.3f} s) fails its "
                        f"checksum: its messages are dropped")
                    pos = body + length
                    continue
                n_problems = len(scan.problems)
                _records(scan, inner, 0, len(inner), True)
                if len(scan.problems) > n_problems:
                    scan.problems[-1] = f"chunk at byte {pos}: {scan.problems[-1]}"
            elif op == OP_HEADER and not in_chunk:
                scan.profile, p = _string(rec, 0)
                scan.library, p = _string(rec, p)
            elif op == OP_DATA_END and not in_chunk:
                (crc,) = _U32.unpack_from(rec, 0) if length >= 4 else (0,)
                scan.checksummed |= crc != 0
                if crc and crc32(buf[:pos]) != crc:
                    scan.damaged = True
                    scan.problems.append(f"the data section (bytes 0-{pos}) fails its checksum: " + (
                        "the damaged chunk above" if scan.bad_chunks else
                        "a record outside the chunks' messages (schema, channel, index) is damaged"))
                return body + length, True
            elif op == OP_FOOTER and not in_chunk:
                return body + length, True
            # other records (indexes, attachments, metadata, statistics) carry nothing we need
        except (IndexError, struct.error, UnicodeDecodeError, ValueError) as exc:
            what = f"record 0x{op:02x} at byte {pos} is malformed: {exc}"
            if not in_chunk and (nxt := _skip_damage(scan, buf, pos, end, what)) is not None:
                pos = nxt
                continue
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


def _data_end_offset(buf: bytes) -> int | None:
    """Byte offset of the top-level DataEnd record (None if the file has none)."""
    pos = len(MAGIC)
    while pos + 9 <= len(buf):
        op = buf[pos]
        (length,) = _U64.unpack_from(buf, pos + 1)
        if op == OP_DATA_END:
            return pos
        pos += 9 + length
    return None


def seal_checksums(path: str | Path) -> bool:
    """Write the data-section CRC of the DataEnd record and the summary CRC of the Footer of a closed MCAP
    file in place (the chunks' CRCs are written as each chunk is, :mod:`.writer`); False if the file has no
    DataEnd.  Per the MCAP spec: the data-section CRC covers every byte before the DataEnd record, the
    summary CRC every byte from the summary start through the Footer's ``summary_offset_start``."""
    path = Path(path)
    buf = path.read_bytes()
    at = _data_end_offset(buf)
    if at is None:
        return False
    with path.open("r+b") as f:
        f.seek(at + 9)
        f.write(_U32.pack(crc32(buf[:at])))
        footer = len(buf) - len(MAGIC) - 29  # opcode, length, summary_start, summary_offset_start, summary_crc
        if footer > at and buf[footer] == OP_FOOTER:
            (summary_start,) = _U64.unpack_from(buf, footer + 9)
            if summary_start:
                f.seek(footer + 25)
                f.write(_U32.pack(crc32(buf[summary_start:footer + 25])))
    return True
