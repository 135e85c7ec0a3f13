"""Recorded live runs: replay gives the recorded barcodes exactly; offline analysis agrees; a restarted,
bag-seeded base station continues with the barcodes of an uninterrupted one.

A live run: in-process emulator + base station (one executor), a test controller publishing phases
(the emulator holds on them), the recorder as a real process.  DDS isolated per run.
"""
from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("swarm_topo_msgs.msg")
from ros_support import Emulation, end_recording, next_domain_id, ros_env, set_process_env, start_recorder, stop

STATION = {"window": 30.0, "n_events": 500, "n_landmarks": 30}
STATION_ARGS = ["--window", "30", "--n-events", "500", "--n-landmarks", "30"]
PHASES = [("I", "NM", 0.0, 20.0), ("II", "WF", 20.0, 40.0)]
HERE = Path(__file__).resolve().parent


def station_overrides():
    from rclpy.parameter import Parameter as P

    return [P("window", P.Type.DOUBLE, STATION["window"]), P("n_events", P.Type.INTEGER, STATION["n_events"]),
            P("n_landmarks", P.Type.INTEGER, STATION["n_landmarks"])]


def station_ros_args():
    return ["--ros-args", "-p", f"window:={STATION['window']}", "-p", f"n_events:={STATION['n_events']}",
            "-p", f"n_landmarks:={STATION['n_landmarks']}"]


class PhaseScript:
    """Publishes the phases of PHASES (transient local), each when the emulator is held at the previous end."""

    def __init__(self, em: Emulation) -> None:
        from swarm_topo_msgs.msg import ControllerPhase
        from swarm_topo_ros.nodes.qos import phase_qos

        self.em = em
        import rclpy

        self.node = rclpy.create_node("test_controller", context=em.ctx)
        self.pub = self.node.create_publisher(ControllerPhase, "/controller/phase", phase_qos())
        self.k = 0
        self.cls = ControllerPhase
        self.node.create_timer(0.02, self._tick)
        em.executor.add_node(self.node)

    def _msg(self, k: int, finished: bool = False):
        from std_msgs.msg import Header

        from swarm_topo_ros.nodes.convert import seconds_to_time

        name, motion, t0, t1 = PHASES[min(k, len(PHASES) - 1)]
        tau = {"NM": 7.69, "WF": math.inf, "RW": 0.0}[motion]
        return self.cls(header=Header(stamp=seconds_to_time(self.em.node.t)), index=min(k, len(PHASES) - 1),
                        name=name, motion=motion, tau_exit=tau, t_start=t0, t_end=t1, finished=finished)

    def _tick(self) -> None:
        if self.k == 0 or (self.k < len(PHASES) and self.em.node.t >= PHASES[self.k - 1][3] - 1e-9):
            self.pub.publish(self._msg(self.k))
            self.k += 1

    def finish(self) -> None:
        self.pub.publish(self._msg(len(PHASES) - 1, finished=True))


def collect_barcodes(em: Emulation) -> list:
    import rclpy

    from swarm_topo_msgs.msg import Barcode
    from swarm_topo_ros.nodes.qos import barcode_qos

    got: list = []
    node = rclpy.create_node("test_barcodes", context=em.ctx)
    node.create_subscription(Barcode, "/barcodes", got.append, barcode_qos())
    em.executor.add_node(node)
    return got


def spin(em: Emulation, seconds: float) -> None:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        em.executor.spin_once(timeout_sec=0.02)


def key(d: dict) -> tuple:
    return (tuple(d["window"]), d["phase_end"], tuple(d["betti"]), tuple(map(tuple, d["barcode"]["h0"])),
            tuple(map(tuple, d["barcode"]["h1"])))


@pytest.fixture(scope="module")
def live_run(tmp_path_factory):
    """A 40 s d2 run with two controller phases, its tags signed (a tag key, as ``--tag-auth``), recorded;
    returns (bag, live barcodes as dicts, env, tags published, the key file)."""
    from rclpy.parameter import Parameter as P

    from swarm_topo_ros.nodes.base_station import BaseStationNode
    from swarm_topo_ros.nodes.convert import barcode_to_dict
    from swarm_topo_ros.protocol.tag_auth import new_key_file

    tmp = tmp_path_factory.mktemp("live")
    tag_key = str(new_key_file(tmp / "tag.key"))
    domain = next_domain_id()
    set_process_env(tmp, domain)
    env = ros_env(tmp, domain)
    bag = tmp / "bag"
    rec = start_recorder(bag, env, flush_period=0.2, log=tmp / "recorder.log")
    em = Emulation(domain, arena="d2", agents=40, duration=40.0, seed=7, tau_exit=math.inf,
                   min_tag_subscribers=2, controller_hold=True, max_lead=20.0, tag_key_file=tag_key)
    bs = BaseStationNode(context=em.ctx, parameter_overrides=station_overrides()
                         + [P("tag_key_file", P.Type.STRING, tag_key)])
    em.executor.add_node(bs)
    got = collect_barcodes(em)
    ctl = PhaseScript(em)
    try:
        assert em.run(wall_timeout=90.0), "emulator did not finish"
        ctl.finish()
        spin(em, 0.5)
        assert bs.wait_idle(30.0)
        spin(em, 1.5)
        assert stop(rec) == 0, (tmp / "recorder.log").read_text()
    finally:
        end_recording(rec, em, bs)
    live = [barcode_to_dict(m) for m in got]
    assert bs.tags_admitted == em.tags_published  # every signed tag checked
    return bag, live, env, em.tags_published, tag_key


def test_live_run_bag_holds_everything(live_run):
    from swarm_topo_ros.bag import open_bag, read_phases, read_tags

    bag, live, _env, n_tags, _key = live_run
    b = open_bag(bag)
    assert b.complete
    assert read_tags(b)[0].size == n_tags
    assert [p.name for p in read_phases(b)][:2] == ["I", "II"] and read_phases(b)[-1].finished
    assert b.topics["/barcodes"].count == len(live) >= 6
    assert sum(d["phase_end"] for d in live) == 2


def test_replay_gives_the_recorded_barcodes_exactly(live_run, tmp_path):
    """With the run's tag key: the recorded MACs check, every tag is admitted as in the run."""
    bag, live, env, n_tags, tag_key = live_run
    out = tmp_path / "replay"
    r = subprocess.run([sys.executable, "-m", "swarm_topo_ros.cli", "replay", str(bag), "--fast",
                        "--domain-id", str(next_domain_id()), *STATION_ARGS, "--tag-key", tag_key,
                        "--out", str(out)],
                       env=env, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["comparison"]["match"] and s["comparison"]["identical"] == len(live)
    assert sorted(map(key, s["barcodes"])) == sorted(map(key, live))
    assert sum(d["phase_end"] for d in s["barcodes"]) == 2
    assert s["barcodes"][-1]["tags_rejected"]["not authenticated"] == 0
    assert s["base_station"]["tags_admitted"] == n_tags


def test_analyze_matches_the_live_barcodes(live_run, tmp_path):
    bag, live, env, n_tags, _key = live_run
    out = tmp_path / "analyze"
    r = subprocess.run([sys.executable, "-m", "swarm_topo_ros.cli", "analyze", str(bag), *STATION_ARGS,
                        "--period", "10", "--out", str(out)], env=env, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["n_tags"] == n_tags and s["lossless"] and (out / "topology.png").exists()
    by_window = {tuple(d["window"]): d for d in live}
    phase_live = {d["phase"]: d for d in live if d["phase_end"]}
    assert [p["name"] for p in s["phases"]] == ["I", "II"] and all(p["closed"] for p in s["phases"])
    for p in s["phases"]:
        d = phase_live[p["name"]]
        assert p["window"] == d["window"] and p["betti"] == d["betti"]
        assert p["intervals"]["0"] == d["barcode"]["h0"] and p["intervals"]["1"] == d["barcode"]["h1"]
    periodic = [d for d in live if not d["phase_end"]]
    assert len(s["periodic"]) == len(periodic) == 4
    for p in s["periodic"]:
        assert tuple(p["window"]) in by_window, (p["window"], sorted(by_window))
        d = by_window[tuple(p["window"])]
        assert p["betti"] == d["betti"] and p["intervals"]["1"] == d["barcode"]["h1"]
        assert p["intervals"]["0"] == d["barcode"]["h0"]


def test_replay_of_a_bag_without_tags_names_what_is_missing(tmp_path):
    from builtin_interfaces.msg import Time
    from rclpy.serialization import serialize_message
    from rosgraph_msgs.msg import Clock

    from swarm_topo_ros.bag import BagWriter
    from swarm_topo_ros.bag.types import CLOCK_TYPE

    with BagWriter(tmp_path / "b") as w:
        w.add_topic("/clock", CLOCK_TYPE)
        w.write("/clock", 1, serialize_message(Clock(clock=Time(sec=1))))
    for cmd in ("replay", "analyze"):
        r = subprocess.run([sys.executable, "-m", "swarm_topo_ros.cli", cmd, str(tmp_path / "b"), "--out",
                            str(tmp_path / cmd)], env=ros_env(tmp_path, next_domain_id()), capture_output=True,
                           text=True, timeout=60)
        assert r.returncode != 0
        assert "no topic /encounter_tags (type swarm_topo_msgs/msg/EncounterTag)" in r.stderr
        assert "/clock (rosgraph_msgs/msg/Clock, 1 messages)" in r.stderr


def _run(tmp: Path, *, restart_at: float | None):
    """A 60 s run (max_lead 20 s); with restart_at, the base station (a process) is SIGKILLed at that sim
    time and a bag-seeded one started.  Returns every barcode seen on /barcodes, as dicts."""
    from swarm_topo_ros.nodes.convert import barcode_to_dict

    tmp.mkdir(parents=True, exist_ok=True)
    domain = next_domain_id()
    set_process_env(tmp, domain)
    env = ros_env(tmp, domain)
    bag = tmp / "bag"
    procs = {"rec": start_recorder(bag, env, flush_period=0.2, log=tmp / "recorder.log")}
    logs = {"s1": open(tmp / "station1.log", "w"), "s2": open(tmp / "station2.log", "w")}
    procs["s1"] = subprocess.Popen([sys.executable, "-m", "swarm_topo_ros.nodes.base_station", *station_ros_args()],
                                   env=env, stdout=logs["s1"], stderr=subprocess.STDOUT)
    em = Emulation(domain, arena="d2", agents=40, duration=60.0, seed=8, tau_exit=math.inf,
                   min_tag_subscribers=2, max_lead=20.0)
    got = collect_barcodes(em)
    state = {"killed_at": None}

    def watch():
        if restart_at is None or state["killed_at"] is not None or em.node.t < restart_at:
            return
        os.kill(procs["s1"].pid, signal.SIGKILL)
        state["killed_at"] = em.node.t
        procs["s2"] = subprocess.Popen([sys.executable, "-m", "swarm_topo_ros.nodes.base_station",
                                        *station_ros_args(), "-p", f"seed_bag:={bag}"],
                                       env=env, stdout=logs["s2"], stderr=subprocess.STDOUT)

    em.node.create_timer(0.01, watch)
    try:
        assert em.run(wall_timeout=90.0), "emulator did not finish: " + (tmp / "station2.log").read_text()[-2000:]
        spin(em, 3.0)
    finally:
        for name, p in procs.items():
            if p.poll() is None:
                stop(p, signal.SIGTERM if name == "rec" else signal.SIGINT)
        for f in logs.values():
            f.close()
        em.close()
    return [barcode_to_dict(m) for m in got], state["killed_at"]


def test_restarted_base_station_seeded_from_the_bag_continues_identically(tmp_path):
    straight, _ = _run(tmp_path / "a", restart_at=None)
    restarted, killed_at = _run(tmp_path / "b", restart_at=25.0)
    assert killed_at is not None and killed_at >= 25.0
    want = {tuple(d["window"]): key(d) for d in straight}
    assert sorted(w[1] for w in want) == [10.0, 20.0, 30.0, 40.0, 50.0, 60.0]
    seen = {}
    for d in restarted:  # both stations' barcodes; the seeded one republishes the early ones
        seen.setdefault(tuple(d["window"]), set()).add(key(d))
    assert set(seen) == set(want)
    assert all(v == {want[w]} for w, v in seen.items())
