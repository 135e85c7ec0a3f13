"""Tag authentication (pure): the key file, the MAC, and tag admission refusing what does not check."""
from __future__ import annotations

import os
import stat

import pytest

from swarm_topo_ros.protocol.tag_admission import REASONS, UNAUTHENTICATED, TagFilter
from swarm_topo_ros.protocol.tag_auth import KEY_BYTES, MAC_BYTES, TagAuth, TagKeyError, load_key, new_key_file

S = 1_000_000_000


def test_a_new_key_file_is_owner_only_fresh_and_loads(tmp_path):
    a, b = new_key_file(tmp_path / "a.key"), new_key_file(tmp_path / "b.key")
    assert stat.S_IMODE(a.stat().st_mode) == 0o600
    ka, kb = load_key(a), load_key(b)
    assert len(ka) == len(kb) == KEY_BYTES and ka != kb
    with pytest.raises(FileExistsError):  # never overwrites a key
        new_key_file(a)


@pytest.mark.parametrize("content, mode, says", [
    ("00" * KEY_BYTES, 0o644, "accessible by group or others"),
    ("00" * KEY_BYTES, 0o640, "chmod 600"),
    ("00" * (KEY_BYTES - 1), 0o600, "does not hold a key"),
    ("not hex", 0o600, "does not hold a key"),
])
def test_a_bad_key_file_is_refused_with_the_reason(tmp_path, content, mode, says):
    path = tmp_path / "k"
    path.write_text(content)
    os.chmod(path, mode)
    with pytest.raises(TagKeyError, match=says):
        load_key(path)
    with pytest.raises(TagKeyError, match="No such file"):
        load_key(tmp_path / "missing")


def test_the_mac_binds_every_field_and_the_key():
    auth, other = TagAuth(bytes(range(KEY_BYTES))), TagAuth(bytes(KEY_BYTES))
    fields = (12, 500_000_000, 3, 7)
    mac = auth.mac(*fields)
    assert len(mac) == MAC_BYTES and auth.verify(*fields, mac)
    assert not other.verify(*fields, mac)
    for k in range(4):  # any one field changed by one
        changed = list(fields)
        changed[k] += 1
        assert not auth.verify(*changed, mac)
    assert not auth.verify(12, 500_000_000, 7, 3, mac)  # the partner's direction has its own MAC
    assert not auth.verify(*fields, b"") and not auth.verify(*fields, bytes(MAC_BYTES))
    with pytest.raises(TagKeyError):
        TagAuth(b"short")


def test_admission_with_a_key_refuses_unauthenticated_tags_forged_pairs_included():
    auth = TagAuth(bytes(range(KEY_BYTES)))
    f = TagFilter(lead_ns=S, max_unclocked=100, auth=auth)
    assert UNAUTHENTICATED in REASONS and f.rejected[UNAUTHENTICATED] == 0
    f.add_status(0, 0, 10)

    def offer(t_ns, i, j, mac):
        return f.add_tag(t_ns // S, t_ns % S, i, j, mac)

    t = S // 2
    # a forged pair without MACs, and one with the MAC of another tag: refused, nothing held
    assert offer(t, 1, 2, bytes(MAC_BYTES)).reason == UNAUTHENTICATED
    assert offer(t, 2, 1, auth.mac(0, t, 1, 2)).reason == UNAUTHENTICATED
    assert f.held == 0 and f.rejected[UNAUTHENTICATED] == 2
    # a real pair is admitted; a replayed copy of one of its tags is a duplicate
    assert offer(t, 3, 4, auth.mac(0, t, 3, 4)).tags == []
    assert offer(t, 4, 3, auth.mac(0, t, 4, 3)).tags == [(t, 3, 4), (t, 4, 3)]
    assert offer(t, 4, 3, auth.mac(0, t, 4, 3)).reason == "duplicate"
    assert f.admitted == 2 and f.offered == f.admitted + f.held + sum(f.rejected.values())
    # without a key the mac is not read (the default: runs without --tag-auth)
    g = TagFilter(lead_ns=S, max_unclocked=100)
    g.add_status(0, 0, 10)
    g.add_tag(0, t, 1, 2)
    assert g.add_tag(0, t, 2, 1, bytes(MAC_BYTES)).tags == [(t, 1, 2), (t, 2, 1)]
