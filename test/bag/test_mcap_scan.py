"""The linear MCAP scanner (bag/mcap_scan.py), pure (no rclpy, no DDS): a bag written by BagWriter is read
back exactly; a file cut off anywhere is read as far as it is intact, and says where it stopped."""
from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from swarm_topo_ros.bag import BagWriter
from swarm_topo_ros.bag.mcap_scan import MAGIC, OP_DATA_END, McapScanError, scan
from swarm_topo_ros.bag.types import STATUS_TYPE, TAG_TYPE, type_hash, typestore
from swarm_topo_ros.timebase import ns_to_stamp

T0 = 1_700_000_000_000_000_000  # a wall-clock log time, ns
BATCHES, PER_BATCH = 3, 10  # messages are flushed (one MCAP chunk) per batch


def _messages() -> list[tuple[str, int, bytes]]:
    """``(topic, log_ns, cdr)``: per batch 8 tags and 2 statuses, log times 1 ms apart, every payload distinct."""
    store = typestore()
    Time, Tag, Status = (store.types[t] for t in ("builtin_interfaces/msg/Time", TAG_TYPE, STATUS_TYPE))
    out = []
    for k in range(BATCHES * PER_BATCH):
        sec, nanosec = ns_to_stamp(100_000_000 * k + 7)
        if k % 5 == 4:
            msg, topic, typ = Status(stamp=Time(sec=sec, nanosec=nanosec), tags_published=k, n_agents=40,
                                     hold_until=float("inf")), "/swarm/status", STATUS_TYPE
        else:
            msg, topic, typ = Tag(stamp=Time(sec=sec, nanosec=nanosec), observer=k % 7, observed=k % 7 + 1, mac=np.zeros(16, np.uint8)), \
                "/encounter_tags", TAG_TYPE
        out.append((topic, T0 + 1_000_000 * k, bytes(store.serialize_cdr(msg, typ))))
    return out


def _write(path: Path, msgs, *, close: bool = True) -> tuple[BagWriter, list[int]]:
    """Write ``msgs`` in batches of PER_BATCH, flushing after each; the file size after each flush."""
    w = BagWriter(path).open()
    w.add_topic("/encounter_tags", TAG_TYPE)
    w.add_topic("/swarm/status", STATUS_TYPE)
    sizes = []
    for k, (topic, log_ns, data) in enumerate(msgs):
        w.write(topic, log_ns, data)
        if k % PER_BATCH == PER_BATCH - 1:
            w.flush()
            sizes.append(w.storage_file.stat().st_size)
    if close:
        w.close()
    return w, sizes


def _read_back(s) -> list[tuple[str, int, bytes]]:
    topic = {cid: ch.topic for cid, ch in s.channels.items()}
    return [(topic[m.channel_id], m.log_time, m.data) for m in s.messages]


def _cut(src: Path, dst: Path, size: int) -> Path:
    shutil.copyfile(src, dst)
    with open(dst, "r+b") as f:
        f.truncate(size)
    return dst


def test_a_closed_bag_is_read_back_exactly(tmp_path):
    msgs = _messages()
    w, _sizes = _write(tmp_path / "b", msgs)
    f = w.storage_file
    s = scan(f)
    assert s.complete and s.has_footer and s.problems == []
    assert _read_back(s) == msgs  # every message: topic, log time (ns) and bytes, in write order
    assert len(s.messages) == BATCHES * PER_BATCH
    assert [m.sequence for m in s.messages] == sorted(m.sequence for m in s.messages)
    raw = f.read_bytes()
    # the data section ends with its DataEnd record (opcode, u64 length 4, u32 crc); the summary follows
    assert raw[s.bytes_read - 13] == OP_DATA_END and raw[s.bytes_read - 12:s.bytes_read - 4] == bytes([4] + [0] * 7)
    assert raw[-len(MAGIC):] == MAGIC and s.bytes_read < len(raw)
    assert s.profile == "ros2"
    assert {ch.topic: s.schemas[ch.schema_id].name for ch in s.channels.values()} == {
        "/encounter_tags": TAG_TYPE, "/swarm/status": STATUS_TYPE}
    for ch in s.channels.values():
        assert ch.message_encoding == "cdr"
        assert ch.metadata["topic_type_hash"] == type_hash(s.schemas[ch.schema_id].name)
        assert "offered_qos_profiles" in ch.metadata
        assert s.schemas[ch.schema_id].encoding == "ros2msg"


def test_a_file_cut_inside_a_chunk_is_read_up_to_the_last_whole_chunk(tmp_path):
    msgs = _messages()
    w, sizes = _write(tmp_path / "b", msgs)
    assert len(sizes) == BATCHES and sizes[0] < sizes[1] < sizes[2]
    for n_whole in (1, 2):
        start = sizes[n_whole - 1]  # the next chunk record starts here
        for size in (start + 3, start + 20, (start + sizes[n_whole]) // 2):
            s = scan(_cut(w.storage_file, tmp_path / f"cut{size}.mcap", size))
            assert not s.complete and not s.has_footer
            assert _read_back(s) == msgs[:n_whole * PER_BATCH], size
            assert s.bytes_read == start
            assert len(s.problems) == 1 and f"at byte {start}" in s.problems[0] and "cut off" in s.problems[0]


def test_a_file_cut_between_records_says_the_writer_did_not_close_it(tmp_path):
    msgs = _messages()
    w, sizes = _write(tmp_path / "b", msgs)
    s = scan(_cut(w.storage_file, tmp_path / "cut.mcap", sizes[1]))
    assert not s.complete and _read_back(s) == msgs[:2 * PER_BATCH] and s.bytes_read == sizes[1]
    assert s.problems == ["the file ends without a DataEnd record (writer did not close it)"]


def test_the_file_of_a_writer_that_is_still_open_holds_what_was_flushed(tmp_path):
    """What a SIGKILLed recorder leaves: the flushed chunks; the unflushed messages are lost."""
    msgs = _messages()
    w, sizes = _write(tmp_path / "b", msgs[:2 * PER_BATCH + 4], close=False)  # 4 messages not flushed
    try:
        s = scan(_cut(w.storage_file, tmp_path / "killed.mcap", w.storage_file.stat().st_size))
        assert not s.complete and not s.has_footer
        assert _read_back(s) == msgs[:2 * PER_BATCH] and s.bytes_read == sizes[1]
    finally:
        w.close()


def test_a_file_cut_inside_the_first_chunk_has_no_channel_and_no_message(tmp_path):
    msgs = _messages()
    w, sizes = _write(tmp_path / "b", msgs)
    s = scan(_cut(w.storage_file, tmp_path / "cut.mcap", sizes[0] // 2))  # the chunk is most of the flush
    assert not s.complete and s.messages == [] and s.channels == {} and len(s.problems) == 1


@pytest.mark.parametrize("content", [b"", b"\x89MCA", b"not an mcap file at all, just text"])
def test_a_file_that_is_not_mcap_is_refused(tmp_path, content):
    f = tmp_path / "x.mcap"
    f.write_bytes(content)
    with pytest.raises(McapScanError, match="not an MCAP file"):
        scan(f)
