"""The base station's pure event store (no rclpy)."""
from __future__ import annotations

import numpy as np
import pytest

from swarm_topo_ros.events import Events
from swarm_topo_ros.timebase import seconds_to_ns
from swarm_topo_ros.topology.event_store import EventStore

S = 1_000_000_000


def test_two_tags_of_an_encounter_are_one_event_and_order_does_not_matter():
    rng = np.random.default_rng(0)
    ev = Events.from_arrays(np.round(rng.uniform(0, 50, 300), 1), rng.integers(0, 20, 300),
                            rng.integers(20, 40, 300)).canonical()
    tags_t = np.concatenate([ev.t, ev.t])
    tags_i = np.concatenate([ev.a, ev.b])
    tags_j = np.concatenate([ev.b, ev.a])
    order = rng.permutation(tags_t.size)
    st = EventStore()
    st.COMPACT_AT = 97  # exercise merging of pending tags with stored events
    for k in order:
        st.add_one(seconds_to_ns(tags_t[k]), int(tags_i[k]), int(tags_j[k]))
    got = st.events()
    assert len(got) == len(ev) and st.n_duplicates == len(ev)
    np.testing.assert_array_equal(got.t, ev.t)
    np.testing.assert_array_equal(got.a, ev.a)
    np.testing.assert_array_equal(got.b, ev.b)
    # windows are inclusive at both ends, like Events.in_window
    w = st.events(10.0, 20.0)
    ref = ev.in_window(10.0, 20.0)
    np.testing.assert_array_equal(w.t, ref.t)


def test_discard_bounds_memory_and_refuses_older_tags():
    st = EventStore()
    st.add(np.arange(100) * S // 10, np.zeros(100), np.ones(100))  # t = 0.0 .. 9.9 s
    assert st.discard_before(5.0) == 50
    assert len(st) == 50 and st.events().t.min() == 5.0
    st.add_one(seconds_to_ns(4.9), 3, 4)
    assert st.n_too_old == 1 and len(st) == 50
    assert st.discard_before(1.0) == 0  # the horizon never moves back
    with pytest.raises(ValueError):
        st.add([S], [2], [2])


@pytest.mark.parametrize("in_order", [True, False])
def test_compacting_in_batches_equals_sorting_everything_once(in_order):
    """Batches merged one at a time (appended when they come later, re-sorted when not; a tag at the last
    stored time that sorts before or equals the last stored one) give the sorted set of distinct triples."""
    rng = np.random.default_rng(int(in_order))
    store, seen = EventStore(), set()
    for k in range(40):
        n = int(rng.integers(0, 30))
        t = (k * 3 if in_order else 0) + rng.integers(0, 4, n)
        i = rng.integers(0, 4, n)
        j = (i + rng.integers(1, 4, n)) % 4
        store.add(t, i, j)
        seen |= {(int(x), min(int(p), int(q)), max(int(p), int(q))) for x, p, q in zip(t, i, j)}
        if k % 3 == 0:
            assert len(store) == len(seen)  # compacts now
    ev = store.events()
    want = sorted(seen)
    assert list(zip(np.rint(ev.t * S).astype(np.int64).tolist(), ev.a.tolist(), ev.b.tolist())) == want
    assert store.n_duplicates == store.n_added - len(want)


def test_a_later_batch_that_starts_with_the_last_stored_event_counts_it_once():
    store = EventStore()
    store.add([5 * S], [1], [2])
    assert len(store) == 1
    store.add([5 * S, 5 * S, 6 * S], [2, 0, 0], [1, 3, 3])  # (5, 1, 2) again; (5, 0, 3) sorts before it
    ev = store.events()
    assert list(zip(ev.t.tolist(), ev.a.tolist(), ev.b.tolist())) == [(5.0, 0, 3), (5.0, 1, 2), (6.0, 0, 3)]
    store.add([6 * S, 7 * S], [3, 1], [0, 2])  # (6, 0, 3) again, then a later one: appended
    assert len(store) == 4 and store.n_duplicates == 2
