"""The base station's tag admission (pure, no rclpy): corroboration, ids, stamps, reconciliation, counts."""
from __future__ import annotations

import random

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from swarm_topo_ros.protocol.tag_admission import (
    AHEAD,
    BEHIND,
    DUPLICATE,
    INVALID_STAMP,
    MALFORMED_REASONS,
    NO_STATUS,
    REASONS,
    SELF_ENCOUNTER,
    UNCORROBORATED,
    UNKNOWN_AGENT,
    TagFilter,
    malformed_reason,
)

S = 1_000_000_000
STEP = S // 10  # the emulator's dt, ns
N = 6  # agents of the small worlds below


def new_filter(lead_ns: int = STEP, max_unclocked: int = 10_000) -> TagFilter:
    return TagFilter(lead_ns=lead_ns, max_unclocked=max_unclocked)


def tag(f: TagFilter, t_ns: int, i: int, j: int):
    return f.add_tag(t_ns // S, t_ns % S, i, j)


def accounted(f: TagFilter) -> bool:
    """Every offered tag is admitted, held, or counted under exactly one reason."""
    return f.offered == f.admitted + f.held + sum(f.rejected.values())


def test_a_corroborated_pair_is_admitted_once_and_counted_for_the_lossless_window():
    f = new_filter()
    f.add_status(0, 0, N)
    assert tag(f, STEP, 0, 1) == ([], False, None) and f.held == 1
    out = tag(f, STEP, 1, 0)
    assert sorted(out.tags) == [(STEP, 0, 1), (STEP, 1, 0)] and f.admitted == 2 and f.held == 0
    assert tag(f, STEP, 0, 1).reason == DUPLICATE and tag(f, STEP, 1, 0).reason == DUPLICATE
    assert f.add_status(STEP, 2, N).confirmed and f.tracker.confirmed_ns == STEP
    assert f.rejected[DUPLICATE] == 2 and accounted(f)


def test_a_one_sided_tag_is_held_then_refused_when_its_window_is_confirmed():
    f = new_filter()
    f.add_status(0, 0, N)
    tag(f, STEP, 4, 5)  # foreign: biobot 5 never reported it
    tag(f, STEP, 4, 5)  # and again: a duplicate, counted once
    tag(f, STEP, 0, 1)
    tag(f, STEP, 1, 0)
    assert f.held == 1 and f.rejected[UNCORROBORATED] == 0
    assert f.add_status(STEP, 2, N).confirmed
    assert f.rejected[UNCORROBORATED] == 1 and f.rejected[DUPLICATE] == 1 and f.held == 0 and accounted(f)
    # its partner arriving now is too late: the window is final
    assert tag(f, STEP, 5, 4).reason == BEHIND


def test_foreign_tags_cannot_make_a_window_look_complete():
    f = new_filter()
    f.add_status(0, 0, N)
    for k in range(20):  # valid-looking, one-sided
        tag(f, STEP, k % 3, 3 + k % 3)
    tag(f, STEP, 0, 1)
    tag(f, STEP, 1, 0)
    assert not f.add_status(STEP, 4, N).confirmed  # 4 real tags announced, 2 arrived
    tag(f, STEP, 2, 5)
    assert tag(f, STEP, 5, 2).confirmed and f.tracker.confirmed_ns == STEP
    assert f.admitted == 4 and f.excess == 0


def test_a_foreign_copy_of_a_real_tag_counts_once_whichever_copy_comes_first():
    f = new_filter()
    f.add_status(0, 0, N)
    tag(f, STEP, 0, 1)  # the copy, before the real one
    tag(f, STEP, 0, 1)  # the real one
    assert not f.add_status(STEP, 2, N).confirmed  # one tag of the two is still missing
    out = tag(f, STEP, 1, 0)
    assert out.confirmed and len(out.tags) == 2 and f.rejected[DUPLICATE] == 1 and f.excess == 0


def test_ids_must_be_agents_of_the_swarm_and_differ():
    f = new_filter()
    f.add_status(0, 0, N)
    assert tag(f, STEP, 2, 2).reason == SELF_ENCOUNTER
    assert tag(f, STEP, 1, N).reason == UNKNOWN_AGENT
    assert tag(f, STEP, 4_000_000_000, 1).reason == UNKNOWN_AGENT
    assert f.add_tag(-1, 0, 0, 1).reason == INVALID_STAMP
    assert f.add_tag(0, S, 0, 1).reason == INVALID_STAMP
    assert f.malformed == 5 and f.admitted == 0 and accounted(f)
    assert malformed_reason(0, 0, 3, 4, None) is None  # ids are judged against a swarm size only


def test_tags_before_the_first_status_wait_for_it_then_are_judged():
    f = new_filter(max_unclocked=3)
    tag(f, STEP, 0, 1)
    tag(f, STEP, 1, 0)
    tag(f, STEP, 0, N + 3)  # unknown only once the status gives the swarm size
    assert f.held == 3
    assert tag(f, STEP, 2, 3).reason == NO_STATUS  # the buffer is full
    out = f.add_status(0, 0, N)
    assert len(out.tags) == 2 and f.rejected[UNKNOWN_AGENT] == 1 and f.held == 0 and accounted(f)


def test_stamps_ahead_of_the_sim_clock_are_refused():
    f = new_filter(lead_ns=S)
    f.add_status(10 * S, 0, N)
    for sec in (1_000_000_000, 2_147_483_647, 12):
        assert f.add_tag(sec, 0, 0, 1).reason == AHEAD
    assert tag(f, 11 * S, 0, 1).reason is None and f.held == 1  # within the lead: held
    assert tag(f, 11 * S + 1, 0, 1).reason == AHEAD
    assert f.rejected[AHEAD] == 4


def test_the_status_step_is_always_allowed_whatever_the_lead():
    f = new_filter(lead_ns=0)
    f.add_status(0, 0, N)
    f.add_status(2 * S, 0, N)  # dt = 2 s
    assert tag(f, 4 * S, 0, 1).reason is None and tag(f, 4 * S + 1, 1, 0).reason == AHEAD


def test_stamps_at_or_before_the_confirmed_time_are_refused():
    f = new_filter()
    f.add_status(0, 0, N)
    tag(f, STEP, 0, 1)
    tag(f, STEP, 1, 0)
    assert f.add_status(STEP, 2, N).confirmed
    for t in (STEP, STEP // 2, 0):  # old stamps inside the current window
        assert tag(f, t, 2, 3).reason == BEHIND
    assert tag(f, STEP, 0, 1).reason == BEHIND  # a late copy of a real tag too
    assert f.rejected[BEHIND] == 4 and accounted(f)


def test_a_forged_pair_gets_in_and_the_totals_show_it():
    """The limit of corroboration: both directions forged with one stamp look like an encounter."""
    f = new_filter()
    f.add_status(0, 0, N)
    for i, j in ((0, 1), (1, 0), (4, 5), (5, 4)):  # a real encounter, then a forged one
        tag(f, STEP, i, j)
    assert f.add_status(STEP, 2, N).confirmed
    assert f.admitted == 4 and f.excess == 2


def test_the_windows_that_hold_forged_pairs_are_known():
    """Issue 22 item 2: the surplus grows over (0.1, 0.2] s only; later and earlier windows are clean."""
    f = new_filter()
    f.add_status(0, 0, N)
    tag(f, STEP, 0, 1), tag(f, STEP, 1, 0)
    assert f.add_status(STEP, 2, N).confirmed
    for i, j in ((2, 3), (3, 2), (4, 5), (5, 4)):  # at 0.2 s: one real encounter and one forged
        tag(f, 2 * STEP, i, j)
    assert f.add_status(2 * STEP, 4, N).confirmed
    tag(f, 3 * STEP, 0, 2), tag(f, 3 * STEP, 2, 0)
    assert f.add_status(3 * STEP, 6, N).confirmed
    assert f.tracker.excess_spans == [(STEP, 2 * STEP)] and f.excess == 2
    assert f.tracker.excess_in(0.15, 0.25) and f.tracker.excess_in(0.0, 0.2)
    assert not f.tracker.excess_in(0.0, 0.1) and not f.tracker.excess_in(0.25, 0.3)


# ------------------------------------------------------------------ property-based
def real_stream(steps: list[list[tuple[int, int]]], late: list[int]) -> list[tuple]:
    """Messages of an honest emulator: per step k its tags (both directions of each pair), then its status.

    ``late[k]`` of step k's tags arrive after that status (DDS orders writers independently), never
    before the previous status.
    """
    out: list[tuple] = [("status", 0, 0)]
    published = 0
    for k, pairs in enumerate(steps, start=1):
        t = k * STEP
        tags = [("tag", t, i, j) for a, b in pairs for i, j in ((a, b), (b, a))]
        published += len(tags)
        cut = len(tags) - min(late[k - 1], len(tags))
        out += tags[:cut] + [("status", t, published)] + tags[cut:]
    return out


pairs_of_a_step = st.lists(st.tuples(st.integers(0, N - 1), st.integers(0, N - 1)).filter(lambda p: p[0] < p[1]),
                           max_size=5, unique=True)
stamp_sec = st.one_of(st.integers(0, 3), st.sampled_from([-1, 10**9, 2**31 - 1]), st.integers(-2**31, 2**31 - 1))
stamp_nsec = st.one_of(st.integers(0, 9).map(lambda k: k * STEP), st.integers(0, 2**32 - 1))
foreign_tag = st.tuples(stamp_sec, stamp_nsec, st.integers(0, N + 2), st.integers(0, N + 2))


def feed(f: TagFilter, messages) -> list[tuple[int, int, int]]:
    admitted = []
    for m in messages:
        if m[0] == "status":
            out = f.add_status(m[1], m[2], N)
        elif m[0] == "tag":
            out = f.add_tag(m[1] // S, m[1] % S, m[2], m[3])
        else:  # a foreign tag: raw fields
            out = f.add_tag(*m[1:])
        admitted += out.tags
    return admitted


def mixed(real: list[tuple], foreign: list[tuple], copies: list[int], seed: int) -> list[tuple]:
    """``real`` in its order, with the foreign tags and copies of real tags inserted at random places."""
    real_tags = [m for m in real if m[0] == "tag"]
    extra = [("foreign", *t) for t in foreign]
    extra += [("tag", *real_tags[c % len(real_tags)][1:]) for c in copies] if real_tags else []
    rng = random.Random(seed)
    out = list(real)
    for m in extra:
        out.insert(rng.randrange(len(out) + 1), m)
    return out


def forged_pairs_removed(foreign: list[tuple], real_keys: set) -> list[tuple]:
    """Drop one tag of each two-sided forgery (its reverse also foreign and neither real)."""
    keys, out = set(), []
    for sec, nsec, i, j in foreign:
        key = (sec, nsec, i, j)
        if (sec, nsec, j, i) in keys and key not in real_keys:
            continue
        keys.add(key)
        out.append((sec, nsec, i, j))
    return out


world = st.integers(1, 12).flatmap(lambda k: st.tuples(st.lists(pairs_of_a_step, min_size=k, max_size=k),
                                                       st.lists(st.integers(0, 3), min_size=k, max_size=k)))


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(world=world, foreign=st.lists(foreign_tag, max_size=40), copies=st.lists(st.integers(0, 10**6), max_size=10),
       seed=st.integers(0, 2**32 - 1))
def test_foreign_tags_never_change_the_admitted_events_and_are_always_counted(world, foreign, copies, seed):
    steps, late = world
    real = real_stream(steps, late)
    real_keys = {(m[1] // S, m[1] % S, m[2], m[3]) for m in real if m[0] == "tag"}
    foreign = forged_pairs_removed(foreign, real_keys)
    f = new_filter()
    admitted = feed(f, mixed(real, foreign, copies, seed))
    # exactly the real encounters, each admitted once, every window confirmed
    assert sorted(admitted) == sorted((m[1], m[2], m[3]) for m in real if m[0] == "tag")
    assert f.tracker.confirmed_ns == len(steps) * STEP and f.excess == 0
    assert accounted(f)
    # malformed foreign tags are counted under their reason
    for reason in MALFORMED_REASONS:
        assert f.rejected[reason] == sum(1 for t in foreign if malformed_reason(*t, N) == reason)
    assert set(f.rejected) == set(REASONS)


@settings(max_examples=300, deadline=None)
@given(world=world, foreign=st.lists(foreign_tag, max_size=60), seed=st.integers(0, 2**32 - 1))
def test_arbitrary_tags_never_crash_and_only_corroborated_encounters_get_in(world, foreign, seed):
    """Forged pairs allowed too: whatever gets in was reported from both sides."""
    steps, late = world
    messages = mixed(real_stream(steps, late), foreign, [], seed)
    offered = {(m[1], m[2], m[3]) for m in messages if m[0] == "tag"}
    offered |= {(s * S + ns, i, j) for _, s, ns, i, j in (m for m in messages if m[0] == "foreign")}
    f = new_filter()
    admitted = feed(f, messages)
    assert len(admitted) == len(set(admitted)) == f.admitted
    assert all((t, j, i) in offered and (t, i, j) in offered for t, i, j in admitted)
    assert accounted(f)
