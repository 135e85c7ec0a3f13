"""Does a recording hold every published tag (bag/coverage.py): the CDR stamps, the recorder's account,
a finished bag's shortfall."""
from __future__ import annotations

import numpy as np
import pytest

from swarm_topo_ros.bag.coverage import CdrError, RecordingProgress, cdr_stamp_ns, cdr_status, tag_shortfall
from swarm_topo_ros.bag.decode import typestore
from swarm_topo_ros.bag.types import STATUS_TYPE, TAG_TYPE

TS = typestore()
Tag, Status, Time = (TS.types[k] for k in (TAG_TYPE, STATUS_TYPE, "builtin_interfaces/msg/Time"))


def tag(sec: int, nanosec: int, a: int = 1, b: int = 2) -> bytes:
    return bytes(TS.serialize_cdr(Tag(stamp=Time(sec=sec, nanosec=nanosec), observer=a, observed=b, mac=np.zeros(16, np.uint8)), TAG_TYPE))


def status(sec: int, nanosec: int, published: int) -> bytes:
    return bytes(TS.serialize_cdr(Status(stamp=Time(sec=sec, nanosec=nanosec), tags_published=published,
                                         n_agents=3, hold_until=float("inf")), STATUS_TYPE))


def test_stamps_and_counts_are_read_from_the_cdr_bytes_in_either_byte_order():
    assert cdr_stamp_ns(tag(12, 300_000_000)) == 12_300_000_000
    assert cdr_status(status(7, 5, 2**40 + 3)) == (7_000_000_005, 2**40 + 3)
    big = bytes(TS.serialize_cdr(Status(stamp=Time(sec=7, nanosec=5), tags_published=9, n_agents=3,
                                        hold_until=0.0), STATUS_TYPE, little_endian=False))
    assert big[:2] == b"\x00\x00" and cdr_status(big) == (7_000_000_005, 9)
    for bad in (b"", b"\x00\x01\x00", b"\x00\x03" + bytes(30)):
        with pytest.raises(CdrError):
            cdr_stamp_ns(bad)


def test_progress_confirms_a_status_once_every_tag_it_counts_is_written():
    pr = RecordingProgress()
    pr.add_status(status(0, 0, 0))
    assert pr.confirmed_ns == 0 and pr.caught_up()
    pr.add_tag(tag(0, 100_000_000))  # step 0.1 s: two tags, the status after them
    pr.add_tag(tag(0, 200_000_000))  # a tag of the next step overtook the first step's second tag
    pr.add_status(status(0, 100_000_000, 2))
    assert pr.confirmed_ns == 0 and not pr.caught_up()  # one tag of 0.1 s is still missing
    pr.add_tag(tag(0, 100_000_000, 2, 1))
    assert pr.confirmed_ns == 100_000_000 and pr.caught_up() and pr.tags == 3 and pr.tags_published == 2
    pr.add_tag(b"\x00\x01")  # written to the bag, but no stamp to count
    assert pr.tags == 4 and pr.malformed == 1


def test_a_stale_status_does_not_lower_tags_published():
    pr = RecordingProgress()
    pr.add_status(status(2, 0, 10))
    pr.add_status(status(1, 0, 4))
    assert pr.tags_published == 10 and pr.statuses == 2


def test_tag_shortfall_counts_the_tags_up_to_the_last_status():
    stamps = np.array([1, 2, 2, 3, 9], dtype=np.int64)
    s = tag_shortfall(stamps, 3, 6)
    assert (s.tags_upto, s.missing) == (4, 2)
    assert s.describe().startswith("the bag holds 4 of the 6 tags its last /swarm/status")
    assert "2 missing (33.3 %)" in s.describe()
    assert tag_shortfall(stamps, 3, 4).missing == 0
