"""Behaviour of the swarm_topo_msgs interfaces (msg_defs/).

Needs the interface package installed (``pip install ./msg_defs`` or a sourced
colcon workspace). Serialization does not need ``rclpy.init()``.
"""
import json
import math
import pathlib
import sys

import pytest

msg = pytest.importorskip('swarm_topo_msgs.msg')
from builtin_interfaces.msg import Time
from rclpy.serialization import deserialize_message, serialize_message
from std_msgs.msg import Header

INF = float('inf')
MSG_NAMES = [
    'EncounterTag', 'EncounterTagArray', 'PersistenceInterval',
    'Barcode', 'ControllerPhase', 'SwarmStatus',
]
MSG_DIR = pathlib.Path(__file__).resolve().parents[1] / 'msg_defs' / 'msg'


def roundtrip(m):
    data = serialize_message(m)
    assert isinstance(data, bytes) and data
    return deserialize_message(data, type(m))


def sample(name):
    """A message of each type with every field set to a non-default value."""
    if name == 'EncounterTag':
        return msg.EncounterTag(stamp=Time(sec=12, nanosec=500_000_000),
                                observer=3, observed=4_000_000_000)
    if name == 'EncounterTagArray':
        return msg.EncounterTagArray(
            stamp=Time(sec=13),
            tags=[sample('EncounterTag'),
                  msg.EncounterTag(stamp=Time(sec=1), observer=7, observed=0)])
    if name == 'PersistenceInterval':
        return msg.PersistenceInterval(dimension=1, birth=0.25, death=INF)
    if name == 'Barcode':
        return msg.Barcode(
            header=Header(stamp=Time(sec=100, nanosec=1)),
            window_start=10.0, window_end=100.0,
            n_events_window=5000, n_events=800, n_landmarks=80, nu=1,
            persistence_threshold=2.5, filtration_end=42.125,
            intervals=[
                msg.PersistenceInterval(dimension=0, birth=0.0, death=INF),
                msg.PersistenceInterval(dimension=0, birth=0.0, death=1.5),
                msg.PersistenceInterval(dimension=1, birth=3.0, death=9.75),
            ],
            betti=[1, 1], phase='I', motion='WF', phase_end=True,
            tags_received=2**40 + 3, tags_dropped=2)
    if name == 'ControllerPhase':
        return msg.ControllerPhase(
            header=Header(stamp=Time(sec=5)), index=2, name='III',
            motion='WF', tau_exit=INF, t_start=600.0, t_end=INF,
            n_switched=19, n_failed=1, finished=True)
    if name == 'SwarmStatus':
        return msg.SwarmStatus(stamp=Time(sec=7, nanosec=3),
                               tags_published=2**63 + 1, n_agents=20,
                               hold_until=INF)
    raise KeyError(name)


@pytest.mark.parametrize('name', MSG_NAMES)
def test_roundtrip_all_fields(name):
    m = sample(name)
    back = roundtrip(m)
    assert back == m
    assert back is not m


@pytest.mark.parametrize('name', MSG_NAMES)
def test_default_roundtrip(name):
    m = getattr(msg, name)()
    assert roundtrip(m) == m


def test_barcode_inf_death_roundtrips_as_inf():
    back = roundtrip(sample('Barcode'))
    deaths = [iv.death for iv in back.intervals]
    assert math.isinf(deaths[0]) and deaths[0] > 0
    assert deaths[1:] == [1.5, 9.75]
    assert [iv.dimension for iv in back.intervals] == [0, 0, 1]
    assert list(back.betti) == [1, 1]
    assert back.tags_received == 2**40 + 3
    assert back.motion == 'WF' and back.phase == 'I' and back.phase_end is True


def test_inf_fields_roundtrip():
    cp = roundtrip(sample('ControllerPhase'))
    assert cp.tau_exit == INF and cp.t_end == INF
    st = roundtrip(sample('SwarmStatus'))
    assert st.hold_until == INF
    assert st.tags_published == 2**63 + 1


def test_encounter_tag_array_preserves_order():
    back = roundtrip(sample('EncounterTagArray'))
    assert [(t.observer, t.observed) for t in back.tags] == [
        (3, 4_000_000_000), (7, 0)]
    assert back.tags[0].stamp == Time(sec=12, nanosec=500_000_000)


def test_defaults():
    t = msg.EncounterTag()
    assert (t.stamp, t.observer, t.observed) == (Time(), 0, 0)
    assert len(msg.EncounterTagArray().tags) == 0

    iv = msg.PersistenceInterval()
    assert (iv.dimension, iv.birth, iv.death) == (0, 0.0, 0.0)

    b = msg.Barcode()
    assert b.header == Header() and b.header.frame_id == ''
    assert (b.window_start, b.window_end) == (0.0, 0.0)
    assert (b.n_events_window, b.n_events, b.n_landmarks, b.nu) == (0, 0, 0, 0)
    assert (b.persistence_threshold, b.filtration_end) == (0.0, 0.0)
    assert len(b.intervals) == 0 and len(b.betti) == 0
    assert (b.phase, b.motion, b.phase_end) == ('', '', False)
    assert (b.tags_received, b.tags_dropped) == (0, 0)

    c = msg.ControllerPhase()
    assert (c.index, c.name, c.motion) == (0, '', '')
    assert (c.tau_exit, c.t_start, c.t_end) == (0.0, 0.0, 0.0)
    assert (c.n_switched, c.n_failed, c.finished) == (0, 0, False)

    s = msg.SwarmStatus()
    assert (s.stamp, s.tags_published, s.n_agents, s.hold_until) == (
        Time(), 0, 0, 0.0)


def test_field_ranges_checked_when_asked():
    # Jazzy's generated setters only range-check with check_fields=True or
    # ROS_PYTHON_CHECK_FIELDS=1. Unchecked, out-of-range integers are NOT
    # rejected: uint8 256 and uint32 2**32 serialize silently as 0, and a
    # negative uint32 makes serialize_message raise SystemError.
    with pytest.raises(AssertionError):
        msg.EncounterTag(observer=-1, check_fields=True)
    with pytest.raises(AssertionError):
        msg.PersistenceInterval(dimension=256, check_fields=True)
    with pytest.raises((AssertionError, OverflowError)):
        msg.Barcode(betti=[-1])  # array('I') rejects it even unchecked
    ok = msg.Barcode(betti=[0, 4294967295], nu=255, check_fields=True)
    assert list(roundtrip(ok).betti) == [0, 4294967295]


def _installed_type_hash(name):
    """RIHS01 hash rosidl generated, from the installed type description."""
    for base in [pathlib.Path(sys.prefix)] + [
            pathlib.Path(p) for p in __import__('os').environ.get(
                'AMENT_PREFIX_PATH', '').split(':') if p]:
        f = base / 'share' / 'swarm_topo_msgs' / 'msg' / f'{name}.json'
        if f.is_file():
            hashes = json.loads(f.read_text())['type_hashes']
            return next(h['hash_string'] for h in hashes
                        if h['type_name'] == f'swarm_topo_msgs/msg/{name}')
    pytest.skip(f'no installed type description for {name}')


def test_rosbags_type_hash_matches_rosidl():
    typesys = pytest.importorskip('rosbags.typesys')
    store = typesys.get_typestore(typesys.Stores.ROS2_JAZZY)
    types = {}
    for name in MSG_NAMES:
        text = (MSG_DIR / f'{name}.msg').read_text()
        types.update(typesys.get_types_from_msg(
            text, f'swarm_topo_msgs/msg/{name}'))
    store.register(types)
    for name in MSG_NAMES:
        assert store.hash_rihs01(f'swarm_topo_msgs/msg/{name}') == \
            _installed_type_hash(name), name
