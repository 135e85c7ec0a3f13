"""One switch's requests, re-sends and give-ups (protocol/switch_round.py)."""
import pytest

from swarm_topo_ros.protocol.switch_round import SwitchRound


class Request:
    """A stand-in for an rclpy future: answered with None (accepted) or a reason."""

    def __init__(self):
        self.answer, self.answered, self.cancelled = None, False, False

    def done(self):
        return self.answered or self.cancelled

    def cancel(self):
        self.cancelled = True


def make(names, now=0.0, request_timeout=1.0, switch_timeout=3.0):
    sent: dict[str, list[Request]] = {n: [] for n in names}

    def send(name):
        sent[name].append(Request())
        return sent[name][-1]

    rnd = SwitchRound(names, now, send, lambda r: r.answer, request_timeout, switch_timeout)
    return rnd, sent


def answer(req, why=None):
    req.answer, req.answered = why, True


def test_accepted_refused_and_silent_biobots():
    rnd, sent = make(["a", "b", "c"])
    assert all(len(v) == 1 for v in sent.values()) and not rnd.poll(0.5)
    answer(sent["a"][0])
    answer(sent["b"][0], "refused: tau_exit must be >= 0")
    assert not rnd.poll(0.9)
    assert rnd.switched == ["a"] and rnd.failed == {"b": "refused: tau_exit must be >= 0"}
    assert not rnd.poll(1.0) and len(sent["c"]) == 2  # re-sent after request_timeout
    assert not rnd.poll(2.5) and len(sent["c"]) == 3
    assert rnd.poll(3.0) and rnd.failed["c"] == "no answer within 3 s (3 requests)"
    assert all(r.cancelled for r in sent["c"])


def test_the_first_answer_decides_and_the_rest_are_cancelled():
    rnd, sent = make(["a"])
    rnd.poll(1.0)
    answer(sent["a"][1])  # the re-sent request is answered; the first response was lost
    assert rnd.poll(1.2) and rnd.switched == ["a"] and sent["a"][0].cancelled


def test_timeouts_must_be_positive():
    with pytest.raises(ValueError):
        make(["a"], request_timeout=0.0)
