"""``launch/prepare.py``: options -> the node processes of a run, their parameters and the matched-reader counts.

Pure (no DDS, no process started): the counts the emulator and the
controller wait for are derived from what each launched node subscribes to,
and must be what the launcher had hard-coded before (tags 1 / 2 with the
recorder, status 2 / 3, phase 3 / 4) for every combination of options.
"""
from __future__ import annotations

import itertools
import re
import stat
from pathlib import Path

import pytest

import swarm_topo_ros
from swarm_topo_ros.defaults import ROS
from swarm_topo_ros.launch import prepare as prep
from swarm_topo_ros.launch.options import LaunchOptions
from swarm_topo_ros.launch.prepare import (
    NODE_SUBSCRIPTIONS,
    RUN_MONITOR_SUBSCRIPTIONS,
    LaunchError,
    child_specs,
    node_subscriptions,
    prepare,
    subscriber_count,
)
from swarm_topo_ros.launch.scenario import resolve_scenario
from swarm_topo_ros.protocol.tag_auth import load_key

NODES = Path(swarm_topo_ros.__file__).resolve().parent / "nodes"

#: What launch/runner.py hard-coded before the counts were derived: record -> (tags, status, phase).
#: tag, status and phase readers (the controller reads the status since it confirms its clock by it: +1)
OLD_COUNTS = {False: (1, 3, 3), True: (2, 4, 4)}


def options(tmp_path: Path, *, record=False, ground_truth=False, adaptive=False, scenario=None, **over):
    scenario = scenario or ("switching" if adaptive else "case1")
    return LaunchOptions(out=tmp_path / "run", scenario=scenario, record=tmp_path / "bag" if record else None,
                         ground_truth=ground_truth, controller="adaptive" if adaptive else "schedule",
                         adaptive={"min_phase": 20.0} if adaptive else {}, **over)


def specs(opt):
    return child_specs(opt, resolve_scenario(opt), opt.out)


def params_of(cmd: list[str]) -> dict[str, str]:
    """``-p name:=value`` pairs of a command line."""
    i = cmd.index("--ros-args")
    pairs = cmd[i + 1:]
    assert pairs[::2] == ["-p"] * (len(pairs) // 2)
    return dict(p.split(":=", 1) for p in pairs[1::2])


COMBOS = list(itertools.product([False, True], [False, True], [False, True]))


@pytest.mark.parametrize("record,ground_truth,adaptive", COMBOS,
                         ids=[f"record={r},gt={g},adaptive={a}" for r, g, a in COMBOS])
def test_derived_counts_are_the_old_hard_coded_ones(tmp_path, record, ground_truth, adaptive):
    cs = specs(options(tmp_path, record=record, ground_truth=ground_truth, adaptive=adaptive))
    by = {c.name: c for c in cs}
    got = (by["emulator"].params["min_tag_subscribers"], by["emulator"].params["min_status_subscribers"],
           by["controller"].params["min_phase_subscribers"])
    assert got == OLD_COUNTS[record]
    # and they are the counts over these very children (+ the run monitor), as the command lines carry them
    subs = [c.subscribes for c in cs]
    assert got == tuple(subscriber_count(t, subs) for t in (ROS.tag_topic, ROS.status_topic, ROS.phase_topic))
    emu = params_of(by["emulator"].cmd)
    assert (emu["min_tag_subscribers"], emu["min_status_subscribers"]) == (str(got[0]), str(got[1]))
    assert params_of(by["controller"].cmd)["min_phase_subscribers"] == str(got[2])


def test_children_without_record(tmp_path):
    cs = specs(options(tmp_path))
    assert [(c.name, c.module) for c in cs] == [("base_station", "swarm_topo_ros.nodes.base_station"),
                                                ("controller", "swarm_topo_ros.nodes.controller"),
                                                ("emulator", "swarm_topo_ros.nodes.emulator")]
    by = {c.name: c for c in cs}
    assert by["controller"].params["schedule_file"] == str(tmp_path / "run" / "schedule.yaml")
    assert "publish_ground_truth" not in by["emulator"].params
    emu = by["emulator"].params
    assert (emu["arena"], emu["agents"], emu["duration"], emu["controller_hold"]) == ("d1", 150, 300.0, True)
    assert emu["max_lead"] == pytest.approx(ROS.max_lead_periods * ROS.barcode_period)
    assert emu["timing_file"] == str((tmp_path / "run" / "logs" / "emulator_timing.json").resolve())
    assert by["base_station"].params == {"barcode_period": ROS.barcode_period, "seed": 0, "use_sim_time": True,
                                         "expect_controller": True}
    assert cs[0].cmd[1:5] == ["-m", "swarm_topo_ros.launch.child", "swarm_topo_ros.nodes.base_station", "--ros-args"]


def test_record_starts_the_recorder_first(tmp_path):
    cs = specs(options(tmp_path, record=True))
    assert [c.name for c in cs] == ["recorder", "base_station", "controller", "emulator"]
    assert cs[0].params == {"bag": str((tmp_path / "bag").resolve())}
    assert cs[0].subscribes == NODE_SUBSCRIPTIONS[prep.RECORDER]


def test_ground_truth_sets_the_emulator_and_the_recorder(tmp_path):
    by = {c.name: c for c in specs(options(tmp_path, record=True, ground_truth=True))}
    assert by["emulator"].params["publish_ground_truth"] is True
    assert by["recorder"].params["ground_truth"] is True
    assert ROS.ground_truth_markers_topic in by["recorder"].subscribes
    # without a recorder only the emulator is told
    assert [c.name for c in specs(options(tmp_path, ground_truth=True))] == ["base_station", "controller", "emulator"]


def test_adaptive_runs_the_adaptive_controller_with_its_parameters(tmp_path):
    by = {c.name: c for c in specs(options(tmp_path, adaptive=True))}
    ctl = by["controller"]
    assert ctl.module == "swarm_topo_ros.nodes.adaptive_controller"
    assert "schedule_file" not in ctl.params and ctl.params["barcode_period"] == ROS.barcode_period
    assert ctl.params["adaptive.min_phase"] == 20.0 and ctl.params["adaptive.sequence"] == ["NM", "WF", "RW", "WF"]
    assert ROS.barcode_topic in ctl.subscribes
    assert by["emulator"].params["tau_exit"] == pytest.approx(7.69)  # the first motion of the sequence, NM


def test_extra_parameters_override(tmp_path):
    opt = options(tmp_path, extra={"emulator": {"min_tag_subscribers": 5, "log_period": 1.0},
                                   "controller": {"switch_timeout": 3.0}})
    by = {c.name: c for c in specs(opt)}
    assert by["emulator"].params["min_tag_subscribers"] == 5 and by["emulator"].params["log_period"] == 1.0
    assert by["controller"].params["switch_timeout"] == 3.0


def test_a_new_reader_changes_the_counts():
    base = [node_subscriptions(prep.BASE_STATION), node_subscriptions(prep.EMULATOR)]
    assert subscriber_count(ROS.tag_topic, base) == 1
    assert subscriber_count(ROS.tag_topic, [*base, {ROS.tag_topic}]) == 2
    assert subscriber_count(ROS.status_topic, base) == 2 and subscriber_count(ROS.status_topic, base, False) == 1
    ctl = [*base, node_subscriptions(prep.CONTROLLER)]
    assert subscriber_count(ROS.status_topic, ctl, False) == 2  # the controller confirms its clock by the status
    assert subscriber_count(ROS.phase_topic, base) == 3
    assert subscriber_count(ROS.clock_topic, base, monitor=True) == 0


def _subscribed_in(path: Path) -> set[str]:
    """Topics of the ``create_subscription(Type, ROS.x_topic, ...)`` calls in a node's source."""
    text = path.read_text()
    names = re.findall(r"create_subscription\(\s*\w+,\s*ROS\.(\w+)", text)
    # one reader per tag shard (protocol/tag_shards.py): counted as the tag topic, one reader per biobot
    shard_readers = re.search(r"for (\w+) in tag_topics\(.*\n\s*self\.create_subscription\(EncounterTag, \1,", text)
    return {getattr(ROS, n) for n in names} | ({ROS.tag_topic} if shard_readers else set())


@pytest.mark.parametrize("module", sorted(set(NODE_SUBSCRIPTIONS) - {prep.RECORDER}))
def test_declared_subscriptions_are_the_nodes(module):
    path = NODES / f"{module.rsplit('.', 1)[1]}.py"
    got = _subscribed_in(path)
    if "wire_controller" in path.read_text():  # a controller: its shared parts and their sim-clock input
        got |= _subscribed_in(NODES / "controller_common.py") | _subscribed_in(NODES / "sim_clock.py")
    if "EmulatorHolds" in path.read_text():  # the emulator: the inputs of its holds
        got |= _subscribed_in(NODES / "emulator_holds.py")
    assert NODE_SUBSCRIPTIONS[module] == got


def test_declared_recorder_and_monitor_subscriptions_are_the_nodes():
    pytest.importorskip("swarm_topo_msgs.msg")
    from swarm_topo_ros.nodes.recorder_topics import recorded_topics

    def topics(**kw) -> set[str]:
        return {t for t, _cls, _typ, _qos in recorded_topics(**kw)}

    assert node_subscriptions(prep.RECORDER) == topics()
    assert node_subscriptions(prep.RECORDER, ground_truth=True) == topics(ground_truth=True)
    # a sharded run: one tag reader per shard, the counts per biobot unchanged (each matches its shard's)
    assert topics(tag_shards=2) == topics() - {ROS.tag_topic} | {"/encounter_tags/shard_0", "/encounter_tags/shard_1"}
    assert RUN_MONITOR_SUBSCRIPTIONS == _subscribed_in(NODES / "run_monitor.py")


def test_tag_shards_go_to_the_emulator_the_base_station_and_the_recorder(tmp_path):
    by = {c.name: c for c in specs(options(tmp_path, record=True, tag_shards=2))}
    assert by["emulator"].params["tag_shards"] == by["base_station"].params["tag_shards"] == 2
    assert by["recorder"].params["tag_shards"] == 2
    # the default: one shard per ROS.max_writers_per_tag_reader biobots, so none up to 250 (the lines of before)
    assert all("tag_shards" not in c.params for c in specs(options(tmp_path, record=True, agents=250)))
    big = {c.name: c for c in specs(options(tmp_path, agents=251, max_biobots=1000))}
    assert big["emulator"].params["tag_shards"] == big["base_station"].params["tag_shards"] == 2
    with pytest.raises(LaunchError, match="more than the 2 biobots"):
        prepare(options(tmp_path, agents=2, tag_shards=3))
    assert not (tmp_path / "run").exists()
    with pytest.raises(LaunchError, match="--tag-shards must be an integer >= 1"):
        prepare(options(tmp_path, tag_shards=0))


def test_prepare_makes_the_output_directory_and_the_schedule(tmp_path, monkeypatch):
    monkeypatch.delenv("ROS_DOMAIN_ID", raising=False)
    out = tmp_path / "run"
    (out / "logs").mkdir(parents=True)
    (out / "logs" / "emulator_timing.json").write_text("{}")  # an earlier run's
    plan = prepare(options(tmp_path, scenario="switching", duration=40.0))
    assert (out / "logs").is_dir() and (out / "ros_log").is_dir()
    assert not (out / "logs" / "emulator_timing.json").exists()
    assert "t_end: 40" in (out / "schedule.yaml").read_text()
    assert plan.domain_id == 0 and plan.run_timeout == 120.0 + 2 * 40.0
    assert plan.phase_names == ["I", "II", "III", "IV"]
    assert [c.name for c in plan.children] == ["base_station", "controller", "emulator"]
    assert plan.env["ROS_DOMAIN_ID"] == "0" and plan.env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    assert plan.env["ROS_LOG_DIR"] == str((out / "ros_log").resolve())
    assert plan.headline().startswith(f"run switching: 250 agents on d3, 4 phases, 40 s of sim time at most, "
                                      f"domain 0, output {out} (Table II phases scaled")


def test_tag_auth_gives_the_emulator_and_the_base_station_a_fresh_owner_only_key(tmp_path, monkeypatch):
    monkeypatch.delenv("ROS_DOMAIN_ID", raising=False)
    key = tmp_path / "run" / "tag.key"
    plan = prepare(options(tmp_path, tag_auth=True))
    first = load_key(key)
    assert stat.S_IMODE(key.stat().st_mode) == 0o600
    files = {c.name: c.params.get("tag_key_file") for c in plan.children}
    assert files == {"base_station": str(key.resolve()), "controller": None, "emulator": str(key.resolve())}
    assert first.hex() not in " ".join(" ".join(c.cmd) for c in plan.children)  # the path, never the key
    prepare(options(tmp_path, tag_auth=True))
    assert load_key(key) != first  # one key per run
    plan = prepare(options(tmp_path))
    assert not key.exists() and all("tag_key_file" not in c.params for c in plan.children)


def test_prepare_adaptive_writes_no_schedule(tmp_path, monkeypatch):
    monkeypatch.setenv("ROS_DOMAIN_ID", "17")
    plan = prepare(options(tmp_path, adaptive=True, run_timeout=5.0))
    assert not (tmp_path / "run" / "schedule.yaml").exists()
    assert plan.domain_id == 17 and plan.run_timeout == 5.0 and plan.phase_names is None
    assert "adaptive phases" in plan.headline()


@pytest.mark.parametrize("setup,message", [
    (lambda t, mp: (t / "bag").mkdir(), "the bag directory already exists"),
    (lambda t, mp: mp.setenv("ROS_DOMAIN_ID", "x1"), "ROS_DOMAIN_ID='x1' in the environment is not an integer"),
    (lambda t, mp: mp.setenv("ROS_DOMAIN_ID", "233"), "must be in 0..232, got 233"),
    (lambda t, mp: mp.setattr(prep, "RECORDER_MODULE", t / "missing.py"), "needs the recorder node"),
])
def test_prepare_refuses_before_creating_anything(tmp_path, monkeypatch, setup, message):
    setup(tmp_path, monkeypatch)
    with pytest.raises(LaunchError, match=re.escape(message)):
        prepare(options(tmp_path, record=True))
    assert not (tmp_path / "run").exists()


def _no_profile(monkeypatch):
    from swarm_topo_ros.fastdds_profile import NO_PROFILE_ENV, PROFILE_ENV

    for k in (*PROFILE_ENV, NO_PROFILE_ENV, "RMW_IMPLEMENTATION"):
        monkeypatch.delenv(k, raising=False)
    monkeypatch.delenv("ROS_DOMAIN_ID", raising=False)


def test_without_room_in_dev_shm_a_run_keeps_fast_dds_transports_and_says_so(tmp_path, monkeypatch):
    from swarm_topo_ros.fastdds_profile import PROFILE_ENV, shm_bytes_needed

    _no_profile(monkeypatch)
    need = shm_bytes_needed(250, 4)  # base station, controller, emulator + the run monitor
    monkeypatch.setattr(prep, "shm_free_bytes", lambda path=prep.SHM_DIR: need)
    plan = prepare(options(tmp_path, scenario="switching"))
    profile = Path(plan.env[PROFILE_ENV[0]]).read_text()
    assert "<type>SHM</type>" in profile and "<segment_size>8388608</segment_size>" in profile
    assert not plan.scenario.notes or "shared memory" not in " ".join(plan.scenario.notes)
    monkeypatch.setattr(prep, "shm_free_bytes", lambda path=prep.SHM_DIR: need - 1)
    plan = prepare(options(tmp_path, scenario="switching"))
    assert "transport_descriptors" not in Path(plan.env[PROFILE_ENV[0]]).read_text()
    note = plan.scenario.notes[-1]
    assert note.startswith("the shared memory for 250 biobots needs about 74 MiB (4 processes x 8 MiB segment")
    assert "MiB free in /dev/shm: Fast DDS's own transports instead" in note and note in plan.headline()
    monkeypatch.setattr(prep, "shm_free_bytes", lambda path=prep.SHM_DIR: None)
    assert "no /dev/shm" in prepare(options(tmp_path, scenario="switching")).scenario.notes[-1]


def test_without_room_in_dev_shm_a_sharded_run_is_refused_before_creating_anything(tmp_path, monkeypatch):
    _no_profile(monkeypatch)
    monkeypatch.setattr(prep, "shm_free_bytes", lambda path=prep.SHM_DIR: 64 * 1024 * 1024)
    with pytest.raises(LaunchError, match=r"needs about 290 MiB .*a sharded run needs it .*--shm-size=1g"):
        prepare(options(tmp_path, scenario="switching", agents=500))
    assert not (tmp_path / "run").exists()


def test_a_profile_of_the_users_is_left_to_decide_the_transport(tmp_path, monkeypatch):
    from swarm_topo_ros.fastdds_profile import PROFILE_ENV

    _no_profile(monkeypatch)
    mine = tmp_path / "mine.xml"
    mine.write_text("<profiles/>")
    monkeypatch.setenv(PROFILE_ENV[0], str(mine))
    monkeypatch.setattr(prep, "shm_free_bytes", lambda path=prep.SHM_DIR: 0)
    plan = prepare(options(tmp_path, scenario="switching", agents=500))  # not refused: the user's profile
    assert plan.env[PROFILE_ENV[0]] == str(mine) and not any("shared memory" in n for n in plan.scenario.notes)
