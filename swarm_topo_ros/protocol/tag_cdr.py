"""An EncounterTag as its CDR bytes (pure): what ``rclpy.serialization.serialize_message`` gives, without rclpy.

The message (``msg/EncounterTag.msg``) is fixed-size, so its little-endian
CDR (``CDR_LE``) is one ``struct`` layout, 36 bytes: the encapsulation
header ``00 01 00 00``, ``stamp.sec`` (int32), ``stamp.nanosec``,
``observer``, ``observed`` (uint32 each) and ``mac`` (``uint8[16]``: no
length, no padding).  A biobot publishes these bytes directly
(``Publisher.publish`` takes serialized bytes): building and converting an
``EncounterTag`` object cost 8-17 us of the publish (10-22 us against
2.4-5.7 us a tag, no subscriber matched, one core; ``bench/bench_tag_publish.py``).  Tags
recorded before ``mac`` existed are 20 bytes (:func:`current_tag_cdr` pads
them).  ``test/protocol/test_tag_cdr.py`` checks the bytes against rclpy's
serializer.
"""
from __future__ import annotations

import struct

__all__ = ["CDR_LE_HEADER", "TAG_CDR_BYTES", "ZERO_MAC", "current_tag_cdr", "encode_tag"]

#: The CDR encapsulation header of a little-endian plain CDR message.
CDR_LE_HEADER = b"\x00\x01\x00\x00"
#: Bytes of one little-endian EncounterTag CDR message: header 4, sec 4, nanosec 4, observer 4, observed 4,
#: mac 16 (36), and 20, without the mac, in bags recorded before it existed.
TAG_CDR_BYTES = (36, 20)
#: The ``mac`` of an unauthenticated tag.
ZERO_MAC = bytes(16)
_TAG = struct.Struct("<4siIII16s")


def encode_tag(sec: int, nanosec: int, observer: int, observed: int, mac: bytes = ZERO_MAC) -> bytes:
    """The CDR bytes of ``EncounterTag(stamp=(sec, nanosec), observer, observed, mac)`` (``mac``: 16 bytes)."""
    if len(mac) != len(ZERO_MAC):
        raise ValueError(f"a tag's mac is {len(ZERO_MAC)} bytes, got {len(mac)}")
    return _TAG.pack(CDR_LE_HEADER, sec, nanosec, observer, observed, mac)


def current_tag_cdr(data: bytes) -> bytes:
    """An EncounterTag's CDR bytes in the current layout: a tag recorded before ``mac`` existed (20 bytes,
    little endian) gets 16 zero bytes, an unauthenticated tag (a ``uint8[16]`` follows the ``uint32`` with no
    padding); any other message is returned as it is.  For what replays or preloads recorded tags."""
    return bytes(data) + ZERO_MAC if len(data) == TAG_CDR_BYTES[1] else data
