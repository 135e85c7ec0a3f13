"""Cost per tag of tag authentication (protocol/tag_auth.py), in one process, best of ``--repeat``.

- sign: an ``EncounterTag`` built as a biobot builds it, without and with its MAC (the emulator's extra cost);
- verify: the base station's check of one received tag (``TagFilter`` with a key);
- the same MAC as HMAC-SHA256, for comparison (the construction not chosen).

    .venv/bin/python bench/bench_tag_auth.py
"""
from __future__ import annotations

import argparse
import hashlib
import hmac
import json
import struct
import timeit

import numpy as np
from builtin_interfaces.msg import Time

from swarm_topo_msgs.msg import EncounterTag
from swarm_topo_ros.protocol.tag_auth import KEY_BYTES, TagAuth


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--number", type=int, default=20000)
    p.add_argument("--repeat", type=int, default=7)
    a = p.parse_args(argv)
    auth = TagAuth(bytes(range(KEY_BYTES)))
    stamp = Time(sec=12, nanosec=500_000_000)
    signed = EncounterTag(stamp=stamp, observer=1, observed=3)
    signed.mac = np.frombuffer(auth.mac(12, 500_000_000, 1, 3), np.uint8)
    fields = struct.Struct("<iIII")
    env = dict(EncounterTag=EncounterTag, stamp=stamp, np=np, auth=auth, m=signed, hmac=hmac, hashlib=hashlib,
               key=bytes(KEY_BYTES), fields=fields)

    def us(stmt: str) -> float:
        return min(timeit.repeat(stmt, globals=env, number=a.number, repeat=a.repeat)) / a.number * 1e6

    plain = us("EncounterTag(stamp=stamp, observer=1, observed=3)")
    with_mac = us("t = EncounterTag(stamp=stamp, observer=1, observed=3); "
                  "t.mac = np.frombuffer(auth.mac(12, 500_000_000, 1, 3), np.uint8)")
    verify = us("auth.verify(m.stamp.sec, m.stamp.nanosec, m.observer, m.observed, m.mac.tobytes())")
    blake = us("auth.mac(12, 500_000_000, 1, 3)")
    hmac_sha = us("hmac.digest(key, fields.pack(12, 500_000_000, 1, 3), 'sha256')[:16]")
    print(json.dumps({"message_us": round(plain, 2), "message_with_mac_us": round(with_mac, 2),
                      "sign_extra_us": round(with_mac - plain, 2), "verify_us": round(verify, 2),
                      "mac_blake2b_us": round(blake, 2), "mac_hmac_sha256_us": round(hmac_sha, 2)}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
