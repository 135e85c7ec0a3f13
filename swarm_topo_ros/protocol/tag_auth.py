"""Authenticated encounter tags: a per-run key, a MAC per tag, checked at the base station (pure, no rclpy).

The pip build of Fast DDS has no DDS-Security plugins, so any writer on the
domain can publish on ``/encounter_tags``.  Tag admission catches every
foreign tag but a forged two-sided *pair* (``protocol/tag_admission.py``);
with a key, the base station rejects those too:

- **the key**: 32 random bytes (``secrets.token_bytes``), one per run,
  written hex-encoded to a file only its owner can read (mode 0600).  The
  launcher makes it in the run's directory and hands its *path* to the
  emulator and the base station (parameter ``tag_key_file``); the key itself
  never goes on the graph.  :func:`load_key` refuses a file that the group or
  others can read, as ssh does for private keys;
- **the MAC**: BLAKE2b in keyed mode (RFC 7693 section 2.9: BLAKE2 with a key
  is a MAC, no HMAC construction needed), a :data:`MAC_BYTES` = 16-byte
  (128-bit) digest, personalised with :data:`PERSON` (domain separation),
  over a fixed 16-byte encoding of the tag's fields, ``struct.pack("<iIII",
  sec, nanosec, observer, observed)``.  It goes in ``EncounterTag.mac``.
  Python's ``hashlib`` has it; 1.0-1.8 us a tag here, against 2.9-3.2 us
  for HMAC-SHA256 (``bench/bench_tag_auth.py``, which also measures the
  cost of signing and checking a tag);
- **the check**: :meth:`TagAuth.verify`, in constant time
  (``hmac.compare_digest``).

What it does not do: a replayed copy of a real tag carries a valid MAC; it is
the same encounter, which tag admission counts as a duplicate (or as behind
the computed windows).  A key only protects a run if the processes that hold
it do (same user, same machine, or the file carried out of band).
"""
from __future__ import annotations

import hmac
import os
import secrets
import stat
import struct
from hashlib import blake2b
from pathlib import Path

__all__ = ["TagAuth", "TagKeyError", "MAC_BYTES", "KEY_BYTES", "PERSON", "new_key_file", "load_key", "tag_bytes"]

MAC_BYTES = 16
KEY_BYTES = 32
#: BLAKE2b personalisation (at most 16 bytes): the protocol and its version.
PERSON = b"swarm_topo_tag1"
_FIELDS = struct.Struct("<iIII")


class TagKeyError(ValueError):
    """A tag key file that is missing, readable by others, or not a key (the message says which)."""


def tag_bytes(sec: int, nanosec: int, observer: int, observed: int) -> bytes:
    """The bytes a tag's MAC is computed over: ``<iIII`` of its four fields (16 bytes)."""
    return _FIELDS.pack(sec, nanosec, observer, observed)


class TagAuth:
    """MACs of tags under one key (see the module docstring).

    Args:
        key: the run's key, :data:`KEY_BYTES` bytes.
    """

    def __init__(self, key: bytes) -> None:
        if len(key) != KEY_BYTES:
            raise TagKeyError(f"a tag key is {KEY_BYTES} bytes, got {len(key)}")
        self._key = bytes(key)

    @classmethod
    def from_file(cls, path: str | Path) -> TagAuth:
        """The authenticator of the key in ``path`` (:func:`load_key`)."""
        return cls(load_key(path))

    def mac(self, sec: int, nanosec: int, observer: int, observed: int) -> bytes:
        """The tag's MAC, :data:`MAC_BYTES` bytes."""
        return blake2b(tag_bytes(sec, nanosec, observer, observed), key=self._key, digest_size=MAC_BYTES,
                       person=PERSON).digest()

    def verify(self, sec: int, nanosec: int, observer: int, observed: int, mac: bytes) -> bool:
        """Whether ``mac`` is the tag's MAC (constant-time comparison)."""
        return hmac.compare_digest(self.mac(sec, nanosec, observer, observed), bytes(mac))


def new_key_file(path: str | Path) -> Path:
    """Write a fresh random key to ``path`` (hex, mode 0600, created exclusively); returns the path."""
    path = Path(path)
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    with os.fdopen(fd, "w") as f:
        f.write(secrets.token_bytes(KEY_BYTES).hex() + "\n")
    return path


def load_key(path: str | Path) -> bytes:
    """The key in ``path``; :class:`TagKeyError` if it is missing, not 64 hex digits, or group/other readable."""
    path = Path(path)
    try:
        mode = path.stat().st_mode
        text = path.read_text().strip()
    except OSError as exc:
        raise TagKeyError(f"tag key file {path}: {exc.strerror or exc}") from None
    if mode & (stat.S_IRWXG | stat.S_IRWXO):
        raise TagKeyError(f"tag key file {path} is accessible by group or others (mode {stat.S_IMODE(mode):o}); "
                          f"chmod 600 it")
    try:
        key = bytes.fromhex(text)
    except ValueError:
        key = b""
    if len(key) != KEY_BYTES:
        raise TagKeyError(f"tag key file {path} does not hold a key ({2 * KEY_BYTES} hex digits)")
    return key
