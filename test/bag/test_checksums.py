"""Bags carry CRC-32 checksums (chunks, data section, summary), and a damaged chunk is named and dropped."""
from __future__ import annotations

from pathlib import Path

import pytest
from tag_bags import write_tag_bag

from swarm_topo_ros.bag import open_bag
from swarm_topo_ros.bag.info import bag_info
from swarm_topo_ros.bag.mcap_scan import OP_CHUNK, scan
from swarm_topo_ros.bag.repair import repair_bag


def _mcap(bag: Path) -> Path:
    return next(bag.glob("*.mcap"))


def _chunk_offsets(buf: bytes) -> list[int]:
    pos, out = 8, []
    while pos + 9 <= len(buf):
        op, length = buf[pos], int.from_bytes(buf[pos + 1:pos + 9], "little")
        if op == OP_CHUNK:
            out.append(pos)
        if op == 0x0F:
            break
        pos += 9 + length
    return out


def test_the_writer_writes_checksums_that_the_mcap_library_accepts(tmp_path):
    mcap_reader = pytest.importorskip("mcap.reader")
    bag = write_tag_bag(tmp_path / "bag", steps=30, flush_every=10)
    s = scan(_mcap(bag))
    assert s.checksummed and s.chunks == 3 and s.bad_chunks == 0 and s.problems == [] and s.complete
    with _mcap(bag).open("rb") as f:  # Foxglove's reader, checking every CRC
        n = sum(1 for _ in mcap_reader.make_reader(f, validate_crcs=True).iter_messages())
    assert n == 90
    assert open_bag(bag).complete


def test_a_damaged_chunk_is_named_its_messages_dropped_and_repair_keeps_the_others(tmp_path):
    bag = write_tag_bag(tmp_path / "bag", steps=30, flush_every=10)
    path = _mcap(bag)
    buf = bytearray(path.read_bytes())
    second = _chunk_offsets(bytes(buf))[1]
    buf[second + 200] ^= 0xFF  # a byte inside the second chunk's messages, not a length
    path.write_bytes(bytes(buf))
    s = scan(path)
    assert s.bad_chunks == 1 and len(s.messages) == 60
    assert any("chunk 2" in p and "fails its checksum" in p for p in s.problems)
    info = bag_info(bag)
    assert not info["complete"] and any("fails its checksum" in p for p in info["problems"])
    repair_bag(bag)
    fixed = open_bag(bag)
    assert sum(t.count for t in fixed.topics.values()) == 60  # the two good chunks
    assert scan(_mcap(bag)).problems == []


def test_a_damaged_record_outside_the_chunks_fails_the_data_section_checksum(tmp_path):
    bag = write_tag_bag(tmp_path / "bag", steps=20, flush_every=10)
    path = _mcap(bag)
    buf = bytearray(path.read_bytes())
    first = _chunk_offsets(bytes(buf))[0]
    # the message index after the first chunk: its record follows the chunk record
    length = int.from_bytes(buf[first + 1:first + 9], "little")
    index = first + 9 + length
    assert buf[index] == 0x07
    buf[index + 9 + 8] ^= 0x01  # inside the index's entries: no chunk checksum covers it
    path.write_bytes(bytes(buf))
    s = scan(path)
    assert s.bad_chunks == 0 and any("data section" in p and "checksum" in p for p in s.problems)


@pytest.mark.slow  # four CLI processes: make test only, not the edit loop
def test_issue_22s_probe_100_flipped_bytes_through_the_commands(tmp_path):
    """100 flipped bytes in the middle of a bag: bag-info exits non-zero naming the checksum, analyze says
    what it dropped, bag-repair keeps the good chunks (the commands a user runs)."""
    import random
    import subprocess
    import sys

    bag = write_tag_bag(tmp_path / "bag", steps=400, flush_every=20)  # 20 chunks
    path = _mcap(bag)
    buf = bytearray(path.read_bytes())
    chunks = _chunk_offsets(bytes(buf))
    lo, hi = chunks[8] + 100, chunks[11] - 100  # inside chunks 9-11, clear of the file's framing
    rng = random.Random(22)
    for pos in rng.sample(range(lo, hi), 100):
        buf[pos] ^= 1 << rng.randrange(8)
    path.write_bytes(bytes(buf))

    def cli(*args):
        return subprocess.run([sys.executable, "-m", "swarm_topo_ros.cli", *args], capture_output=True, text=True,
                              timeout=120)

    info = cli("bag-info", str(bag))
    assert info.returncode != 0 and "checksum" in info.stdout + info.stderr
    out = cli("analyze", str(bag), "--no-figures", "--out", str(tmp_path / "analysis"))
    said = out.stdout + out.stderr
    assert "checksum" in said and ("dropped" in said or out.returncode != 0), said
    repaired = cli("bag-repair", str(bag))
    assert repaired.returncode == 0, repaired.stdout + repaired.stderr
    fixed = open_bag(bag)
    good = sum(t.count for t in fixed.topics.values())
    assert 1200 - 4 * 60 <= good < 1200  # the damaged chunks (3, maybe 4) gone, the ones after them kept
    assert scan(_mcap(bag)).problems == []
    # the repaired file is sound, and bag-info says what it lacks: the damaged chunks' tags
    after = cli("bag-info", str(bag))
    assert after.returncode == 1 and "missing" in after.stdout and "checksum" not in after.stdout
