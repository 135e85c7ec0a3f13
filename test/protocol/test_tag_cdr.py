"""An EncounterTag's CDR bytes without rclpy: byte for byte what rclpy's serializer gives."""
from __future__ import annotations

import struct

import pytest

from swarm_topo_ros.protocol.tag_cdr import TAG_CDR_BYTES, ZERO_MAC, current_tag_cdr, encode_tag


@pytest.mark.parametrize("sec,nanosec,observer,observed,mac", [
    (0, 0, 0, 1, ZERO_MAC), (12, 300_000_000, 3, 9, ZERO_MAC), (2**31 - 1, 999_999_999, 2**32 - 1, 0, bytes(range(16))),
    (400, 100_000_000, 249, 17, b"\xff" * 16)])
def test_the_bytes_are_rclpys(sec, nanosec, observer, observed, mac):
    pytest.importorskip("swarm_topo_msgs.msg")
    from builtin_interfaces.msg import Time
    from rclpy.serialization import deserialize_message, serialize_message

    from swarm_topo_msgs.msg import EncounterTag

    msg = EncounterTag(stamp=Time(sec=sec, nanosec=nanosec), observer=observer, observed=observed, mac=list(mac))
    data = encode_tag(sec, nanosec, observer, observed, mac)
    assert data == serialize_message(msg) and len(data) == TAG_CDR_BYTES[0]
    back = deserialize_message(data, EncounterTag)
    assert (back.stamp.sec, back.stamp.nanosec, back.observer, back.observed, bytes(back.mac)) == (
        sec, nanosec, observer, observed, mac)


def test_a_wrong_mac_length_or_field_range_is_refused_and_old_tags_are_padded():
    with pytest.raises(ValueError, match="16 bytes, got 15"):
        encode_tag(1, 0, 1, 2, bytes(15))
    with pytest.raises(struct.error):  # nanosec is a uint32
        encode_tag(1, -1, 1, 2)
    new = encode_tag(5, 7, 1, 2)
    assert current_tag_cdr(new[:TAG_CDR_BYTES[1]]) == new and current_tag_cdr(new) == new
