"""The prepare step of a launch: options -> the child processes to start, the output directory, the schedule.

:func:`prepare` checks the options (:class:`LaunchError`, exit code 2, before
anything exists on disk), creates ``OUT/logs`` and ``OUT/ros_log``, writes
``OUT/schedule.yaml`` (and with ``tag_auth`` a fresh key, ``OUT/tag.key``) and returns a :class:`RunPlan`: the resolved
:class:`~swarm_topo_ros.launch.scenario.RunScenario`, the ROS domain, the
environment and one :class:`ChildSpec` per node process, in start order.

Matched-reader counts.  The emulator waits for ``min_tag_subscribers``
readers of ``/encounter_tags`` and ``min_status_subscribers`` of
``/swarm/status`` before its first step, the controller for
``min_phase_subscribers`` of ``/controller/phase`` before phase 0.  Each
:class:`ChildSpec` declares the topics its node subscribes to
(:data:`NODE_SUBSCRIPTIONS`), the launcher's in-process run monitor has
:data:`RUN_MONITOR_SUBSCRIPTIONS`, and every count is
:func:`subscriber_count` over the children that run and the monitor: a child
added, or one that subscribes to one topic more, changes the counts with it.
No rclpy here.
"""
from __future__ import annotations

import math
import os
import shutil
import sys
from collections.abc import Iterable
from dataclasses import asdict, dataclass, replace
from pathlib import Path

from swarm_topo_ros.control import schedule as sched
from swarm_topo_ros.defaults import EXPLORED, ROS
from swarm_topo_ros.fastdds_profile import (
    DEFAULT_TAG_TOPICS,
    LOCALHOST_INTERFACES,
    NO_PROFILE_ENV,
    SHM_DIR,
    ensure_profile,
    profile_configured,
    shm_bytes_needed,
    shm_sizes,
)
from swarm_topo_ros.launch.options import LaunchOptions
from swarm_topo_ros.launch.scenario import LaunchError, RunScenario, resolve_scenario
from swarm_topo_ros.protocol.tag_auth import new_key_file
from swarm_topo_ros.protocol.tag_shards import shards_for, tag_topics

PACKAGE_PARENT = Path(__file__).resolve().parents[2]
RECORDER_MODULE = Path(__file__).resolve().parents[1] / "nodes" / "recorder.py"

EMULATOR = "swarm_topo_ros.nodes.emulator"
BASE_STATION = "swarm_topo_ros.nodes.base_station"
CONTROLLER = "swarm_topo_ros.nodes.controller"
ADAPTIVE_CONTROLLER = "swarm_topo_ros.nodes.adaptive_controller"
RECORDER = "swarm_topo_ros.nodes.recorder"
#: the run's tag key with ``tag_auth`` (mode 0600, in the output directory)
TAG_KEY_FILE = "tag.key"

#: The topics each launched node subscribes to (its ``create_subscription`` calls; the controllers'
#: ``/clock`` and, with ``clock_hold`` as launched, ``/swarm/status`` are ``nodes/sim_clock.py``'s),
#: without the ``/clock`` subscription of ``use_sim_time``.
#: ``test/launch/test_prepare.py`` checks them against the nodes' source.
NODE_SUBSCRIPTIONS: dict[str, frozenset[str]] = {
    EMULATOR: frozenset({ROS.phase_topic, ROS.barcode_topic, ROS.recorder_status_topic}),
    BASE_STATION: frozenset({ROS.tag_topic, ROS.status_topic, ROS.phase_topic}),
    CONTROLLER: frozenset({ROS.clock_topic, ROS.status_topic}),
    ADAPTIVE_CONTROLLER: frozenset({ROS.clock_topic, ROS.status_topic, ROS.barcode_topic}),
    RECORDER: frozenset({ROS.tag_topic, ROS.status_topic, ROS.clock_topic, ROS.barcode_topic, ROS.phase_topic}),
}
#: What the recorder records in addition with its ``ground_truth`` parameter (``nodes/recorder_topics.recorded_topics``).
RECORDER_GROUND_TRUTH = frozenset({ROS.ground_truth_topic, ROS.ground_truth_markers_topic,
                                   ROS.ground_truth_arena_topic})
#: The launcher's in-process monitor (``nodes/run_monitor.RunMonitorNode``), a reader like the children.
RUN_MONITOR_SUBSCRIPTIONS = frozenset({ROS.status_topic, ROS.barcode_topic, ROS.phase_topic,
                                       ROS.ground_truth_topic, ROS.recorder_status_topic})


def node_subscriptions(module: str, ground_truth: bool = False) -> frozenset[str]:
    """The topics the node of ``module`` subscribes to (the recorder's ground-truth topics with ``ground_truth``)."""
    topics = NODE_SUBSCRIPTIONS[module]
    return topics | RECORDER_GROUND_TRUTH if module == RECORDER and ground_truth else topics


def subscriber_count(topic: str, subscriptions: Iterable[Iterable[str]], monitor: bool = True) -> int:
    """Readers of ``topic``: the children whose subscriptions hold it, plus the run monitor if it runs and reads it."""
    return sum(topic in s for s in subscriptions) + int(monitor and topic in RUN_MONITOR_SUBSCRIPTIONS)


def ros_value(v) -> str:
    """A parameter value as ``--ros-args -p name:=VALUE`` YAML (floats stay floats, inf is .inf)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return ".nan"
        if math.isinf(v):
            return ".inf" if v > 0 else "-.inf"
        return repr(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(ros_value(x) for x in v) + "]"
    s = str(v)
    return "'" + s.replace("'", "''") + "'"


def ros_args(params: dict) -> list[str]:
    args = ["--ros-args"]
    for k, v in params.items():
        args += ["-p", f"{k}:={ros_value(v)}"]
    return args


@dataclass(frozen=True)
class ChildSpec:
    """One node process: its name (``OUT/logs/NAME.out``), module, ROS parameters and subscribed topics."""

    name: str
    module: str
    params: dict
    subscribes: frozenset[str]

    @property
    def cmd(self) -> list[str]:
        """``python -m swarm_topo_ros.launch.child MODULE --ros-args -p ...``."""
        return [sys.executable, "-m", "swarm_topo_ros.launch.child", self.module, *ros_args(self.params)]


def child_specs(opt: LaunchOptions, sc: RunScenario, out: Path) -> list[ChildSpec]:
    """The node processes of a run, in start order: recorder (with ``record``), base station, controller, emulator.

    The emulator's ``min_tag_subscribers`` / ``min_status_subscribers`` and
    the controller's ``min_phase_subscribers`` are :func:`subscriber_count` of
    these children and the run monitor.
    """
    logs = out / "logs"
    ctl_module = CONTROLLER if sc.adaptive is None else ADAPTIVE_CONTROLLER
    roster = ([("recorder", RECORDER)] if opt.record else []) + [
        ("base_station", BASE_STATION), ("controller", ctl_module), ("emulator", EMULATOR)]
    subs = {name: node_subscriptions(module, ground_truth=opt.ground_truth) for name, module in roster}

    def readers(topic: str) -> int:
        return subscriber_count(topic, subs.values())

    emu: dict[str, object] = {"arena": sc.arena, "agents": sc.agents, "seed": int(opt.seed), "duration": float(sc.duration),
           "tau_exit": float(sc.first_tau_exit), "realtime_factor": float(opt.realtime_factor),
           "dt": float(opt.dt), "controller_hold": True, "max_lead": ROS.max_lead_periods * float(opt.barcode_period),
           "min_tag_subscribers": readers(ROS.tag_topic),
           # the run monitor counts: a monitor matched late missed every status of a short run
           "min_status_subscribers": readers(ROS.status_topic), "log_period": 50.0,
           # evaluation only: positions for the summary's explored-region truth (never read by the base station)
           "ground_truth_period": float(EXPLORED.sample_period),
           "timing_file": str((logs / "emulator_timing.json").resolve())}
    # a controller always runs: the first periodic barcodes wait for its first phase (however late it arrives)
    base: dict[str, object] = {"barcode_period": float(opt.barcode_period), "seed": int(opt.seed), "use_sim_time": True,
                               "expect_controller": True}
    # every reader of the phases must be there for phase 0's messages (a monitor matched late lost its counts)
    ctl: dict[str, object] = {"agents": sc.agents, "use_sim_time": True, "startup_timeout": float(opt.startup_timeout),
           "min_phase_subscribers": readers(ROS.phase_topic), "clock_hold": True,
           # the emulator creates the biobots at the first phase's tau_exit: phase 0 needs no request
           "created_tau_exit": float(sc.first_tau_exit),
           "timing_file": str((logs / "controller_timing.json").resolve())}
    if sc.adaptive is None:
        ctl["schedule_file"] = str(out / "schedule.yaml")
    else:
        ctl["barcode_period"] = float(opt.barcode_period)
        ctl.update({f"adaptive.{k}": list(v) if isinstance(v, tuple) else v for k, v in asdict(sc.adaptive).items()})
    rec: dict[str, object] = {"bag": str(Path(opt.record).resolve())} if opt.record else {}
    if opt.record:  # the swarm never runs ahead of what the bag holds (docs/ros_graph.md, "Recording")
        emu["recorder_hold"] = True
    if opt.tag_auth:  # the key's path, never the key, goes on the command lines
        emu["tag_key_file"] = base["tag_key_file"] = str((out / TAG_KEY_FILE).resolve())
    shards = run_tag_shards(opt, sc)
    if shards > 1:  # one tag reader per shard in the base station and the recorder; K = 1: the lines of before
        emu["tag_shards"] = base["tag_shards"] = shards
        if opt.record:
            rec["tag_shards"] = shards
    if opt.ground_truth:  # evaluation only; off, the command lines are those of a run without it
        emu["publish_ground_truth"] = True
        rec["ground_truth"] = True
    for d, key in ((emu, "emulator"), (base, "base_station"), (ctl, "controller")):
        d.update(opt.extra.get(key, {}))
    params: dict[str, dict[str, object]] = {"recorder": rec, "base_station": base, "controller": ctl, "emulator": emu}
    return [ChildSpec(name, module, params[name], subs[name]) for name, module in roster]


def run_tag_shards(opt: LaunchOptions, sc: RunScenario) -> int:
    """The run's tag shards: ``opt.tag_shards``, else one per ``ROS.max_writers_per_tag_reader`` biobots;
    :class:`LaunchError` when there are more shards than biobots."""
    shards = int(opt.tag_shards) if opt.tag_shards is not None else shards_for(sc.agents)
    if shards > sc.agents:
        raise LaunchError(f"--tag-shards {shards} is more than the {sc.agents} biobots (a shard without a writer)")
    return shards


def shm_free_bytes(path: str = SHM_DIR) -> int | None:
    """Free bytes of the shared-memory file system (None: there is none at ``path``)."""
    try:
        return int(shutil.disk_usage(path).free)
    except OSError:
        return None


def shared_memory_choice(biobots: int, participants: int, tag_shards: int) -> tuple[bool, str | None]:
    """Whether the run's processes get the sized shared-memory transport, and a note when they do not.

    The transport needs :func:`~swarm_topo_ros.fastdds_profile.shm_bytes_needed` of ``SHM_DIR`` (a
    container's default 64 MB holds it up to about 150 biobots).  Without room, a single-topic run keeps Fast
    DDS's own transports (it works: barcode latency spikes of seconds after a clustered start); a sharded run
    is refused (:class:`LaunchError`): with Fast DDS's transports 1000 biobots stalled (docs/ros_graph.md).
    A profile of the user's (or ``NO_PROFILE_ENV``) is left to decide: nothing is checked.
    """
    if profile_configured() or os.environ.get(NO_PROFILE_ENV):
        return True, None  # the user's profile, or Fast DDS's defaults, decide (ensure_profile writes none)
    need, free = shm_bytes_needed(biobots, participants), shm_free_bytes()
    if free is not None and free >= need:
        return True, None
    mib = 1024 * 1024
    have = "no " + SHM_DIR if free is None else f"{free / mib:.0f} MiB free in {SHM_DIR}"
    why = (f"the shared memory for {biobots} biobots needs about {need / mib:.0f} MiB ({participants} processes x "
           f"{shm_sizes(biobots)[0] // mib} MiB segment + port file); {have}")
    if tag_shards > 1:
        raise LaunchError(f"{why}: a sharded run needs it (give the machine or container more, e.g. "
                          f"docker run --shm-size={max(1, math.ceil(2 * need / 1024 ** 3))}g)")
    return False, f"{why}: Fast DDS's own transports instead (expect barcode latency spikes of seconds)"


def child_env(domain_id: int, out: Path, tag_shards: int = 1, biobots: int = ROS.shm_reference_biobots,
              shm_transport: bool = True) -> dict:
    """The children's environment: the run's domain, localhost discovery, ``OUT/ros_log``, this package first,
    and (unless a profile file or another RMW is configured) ``OUT/fastdds_profile.xml``: the package's reader
    limits with no local endpoint matching, which no launched process needs (each one's node reads only
    what other processes publish) and which makes creating the biobots about 3x faster, the tag
    writers' settings for the run's ``tag_shards`` shard topics, and (``shm_transport``, see
    :func:`shared_memory_choice`) the shared-memory transport sized for the run's ``biobots``
    (``fastdds_profile.shm_sizes``: room for the clustered start's burst), with UDP on localhost as the
    run's discovery (:mod:`swarm_topo_ros.fastdds_profile`).  ``OUT`` must exist."""
    env = dict(os.environ)
    sharded = tag_shards > 1
    ensure_profile(env, ignore_local_endpoints=True, path=out / "fastdds_profile.xml",
                   tag_writer_topics=DEFAULT_TAG_TOPICS + (tag_topics(tag_shards) if sharded else ()),
                   shm_transport=shm_transport, udp_interfaces=LOCALHOST_INTERFACES if shm_transport else (),
                   shm_biobots=biobots)
    env["ROS_DOMAIN_ID"] = str(domain_id)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["ROS_LOG_DIR"] = str((out / "ros_log").resolve())
    env["PYTHONUNBUFFERED"] = "1"
    env["PYTHONPATH"] = os.pathsep.join([str(PACKAGE_PARENT), *filter(None, [env.get("PYTHONPATH")])])
    return env


def domain_id_of(opt: LaunchOptions) -> int:
    """``opt.domain_id``, else ``$ROS_DOMAIN_ID``, else 0; :class:`LaunchError` if not an id in 0..232."""
    try:
        domain_id = opt.domain_id if opt.domain_id is not None else int(os.environ.get("ROS_DOMAIN_ID", "0") or 0)
    except ValueError:
        raise LaunchError(f"ROS_DOMAIN_ID={os.environ.get('ROS_DOMAIN_ID')!r} in the environment is not an "
                          "integer (or give --domain-id)") from None
    if not 0 <= domain_id <= 232:
        raise LaunchError(f"--domain-id (or $ROS_DOMAIN_ID) must be in 0..232, got {domain_id}")
    return domain_id


@dataclass
class RunPlan:
    """What :func:`prepare` decided: everything the supervise and finish steps need besides the options."""

    scenario: RunScenario
    out: Path
    domain_id: int
    children: list[ChildSpec]
    env: dict
    run_timeout: float  # wall s for the whole run
    max_lead: float  # s of sim time (the emulator's max_lead)

    @property
    def phase_names(self) -> list[str] | None:
        """The phases whose barcodes complete the run; None (adaptive): those the controller publishes."""
        return [p.name for p in self.scenario.phases] if self.scenario.adaptive is None else None

    def headline(self) -> str:
        """The launcher's first line."""
        sc = self.scenario
        what = f"{len(sc.phases)} phases" if sc.adaptive is None else "adaptive phases"
        return (f"run {sc.name}: {sc.agents} agents on {sc.arena}, {what}, {sc.duration:g} s of sim time at most, "
                f"domain {self.domain_id}, output {self.out}" + (f" ({'; '.join(sc.notes)})" if sc.notes else ""))


def prepare(opt: LaunchOptions) -> RunPlan:
    """Options -> :class:`RunPlan`; creates ``OUT/logs``, ``OUT/ros_log``, ``OUT/fastdds_profile.xml`` (see
    :func:`child_env`) and (fixed schedule) ``OUT/schedule.yaml``.

    Raises :class:`LaunchError` (message without the ``swarm-topo run:``
    prefix) for options no run can take, before anything is created.
    Timing files of an earlier run in ``OUT/logs`` are removed.
    """
    sc = resolve_scenario(opt)
    shards = run_tag_shards(opt, sc)  # more shards than biobots: refused before anything is created
    if opt.record is not None:
        if not RECORDER_MODULE.exists():
            raise LaunchError(f"--record needs the recorder node ({RECORDER_MODULE}), which is not installed")
        if Path(opt.record).exists():
            raise LaunchError(f"--record {opt.record}: the bag directory already exists")
    domain_id = domain_id_of(opt)
    out = Path(opt.out)
    children = child_specs(opt, sc, out)
    shm, note = shared_memory_choice(sc.agents, len(children) + 1, shards)  # + the launcher's run monitor
    if note is not None:
        sc = replace(sc, notes=(*sc.notes, note))
    (out / "logs").mkdir(parents=True, exist_ok=True)
    (out / "ros_log").mkdir(exist_ok=True)
    for name in ("emulator_timing.json", "controller_timing.json"):  # never an earlier run's
        (out / "logs" / name).unlink(missing_ok=True)
    (out / TAG_KEY_FILE).unlink(missing_ok=True)  # a key serves one run
    if opt.tag_auth:
        new_key_file(out / TAG_KEY_FILE)
    if sc.adaptive is None:
        sched.dump_yaml(sc.phases, out / "schedule.yaml")
    run_timeout = opt.run_timeout if opt.run_timeout is not None else 120.0 + 2.0 * sc.duration
    return RunPlan(sc, out, domain_id, children,
                   child_env(domain_id, out, shards, sc.agents, shm), run_timeout,
                   ROS.max_lead_periods * opt.barcode_period)
