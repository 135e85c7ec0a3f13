"""Launch a run of the node graph as separate processes, watch it, stop it, summarise it.

:func:`launch` starts (each its own process, ``python -m swarm_topo_ros.launch.child MODULE --ros-args -p ...``)

- the emulator with its N biobot nodes (``controller_hold``, ``max_lead`` =
  2 barcode periods, ``min_tag_subscribers`` = 1, 2 with the recorder, as
  ``docs/ros_graph.md`` says the launcher sets them);
- the base station;
- the controller, with the resolved schedule written to ``OUT/schedule.yaml``
  (``controller="schedule"``), or the adaptive controller
  (``nodes/adaptive_controller.py``, ``controller="adaptive"``), which ends
  phases from the barcodes, with ``adaptive.*`` parameters;
- the recorder when ``record`` is set (``swarm_topo_ros/nodes/recorder.py``);

with ``ground_truth`` (``--ground-truth``) the emulator also publishes the
viewer stream (``publish_ground_truth``: ``/ground_truth/markers``, the
latched ``/ground_truth/arena``) and the recorder records the three
``/ground_truth/*`` topics; without it neither parameter is passed;

with ``ROS_DOMAIN_ID``, ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` and
``ROS_LOG_DIR=OUT/ros_log``; each child's stdout/stderr go to
``OUT/logs/NAME.out`` / ``NAME.err``.  An in-process
:class:`~swarm_topo_ros.nodes.run_monitor.RunMonitorNode` shows progress and
collects the phase-end barcodes.  The run is complete when the controller's
``finished`` message and a phase-end barcode for every phase have arrived.
Then (or on Ctrl-C / SIGTERM, a child that died, or the wall timeout) every
child gets SIGINT, then SIGTERM, then SIGKILL after timeouts (the recorder
last, so it drains what the others sent).  ``OUT/summary.json`` and
``OUT/barcodes.png`` are written whenever a monitor was up.

The emulator and the controller write their start-up times to
``OUT/logs/emulator_timing.json`` / ``controller_timing.json`` (their
``timing_file`` parameter); ``summary.json`` gets ``startup_s`` (per stage),
``step_wall_s`` and ``barcode_latency_s`` from them and from the monitor
(``launch/timing.py``), and the last printed line shows them.

Exit code: 0 complete; 1 a child died, the run stalled or timed out; 2 bad
options; 130 interrupted.
"""
from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

from swarm_topo_ros.control import schedule as sched
from swarm_topo_ros.defaults import EXPLORED, MOTION, ROS
from swarm_topo_ros.launch.scenario import (CONTROLLERS, SCENARIOS, LaunchError, Scenario, adaptive_params,
                                            resolve_scenario)
from swarm_topo_ros.launch.summary import build_summary, phase_table, phases_ran, plot_phase_barcodes
from swarm_topo_ros.launch.timing import (barcode_latency_summary, format_timing, read_timing, startup_summary,
                                          step_wall)

__all__ = ["CONTROLLERS", "SCENARIOS", "LaunchError", "LaunchOptions", "Scenario", "adaptive_params",
           "build_summary", "launch", "phase_table", "plot_phase_barcodes", "resolve_scenario", "ros_args"]

PACKAGE_PARENT = Path(__file__).resolve().parents[2]
RECORDER_MODULE = Path(__file__).resolve().parents[1] / "nodes" / "recorder.py"
#: The emulator runs at most this many barcode periods of sim time ahead of the
#: newest barcode (flow control: bounded queues; must be >= 1, see docs/ros_graph.md).
MAX_LEAD_PERIODS = 1.5


@dataclass
class LaunchOptions:
    """What to run.  Times in s of sim time unless said wall."""

    out: Path
    scenario: str = "switching"
    arena: str | None = None  # None = the scenario's
    agents: int | None = None  # None = the scenario's
    max_biobots: int = ROS.max_graph_biobots  # larger swarms are refused up front (the reason: defaults.py)
    duration: float | None = None  # None = the scenario's; switching: Table II scaled to it
    seed: int = 0
    schedule: Path | None = None  # YAML/JSON schedule file (replaces the scenario's phases)
    controller: str = "schedule"  # or "adaptive": phases end from the barcodes (switching scenario)
    adaptive: dict = field(default_factory=dict)  # AdaptiveParams field -> value (controller "adaptive")
    realtime_factor: float = 0.0  # 0 = as fast as possible
    domain_id: int | None = None  # None = ROS_DOMAIN_ID from the environment, else 0
    barcode_period: float = ROS.barcode_period
    dt: float = MOTION.dt
    record: Path | None = None  # bag directory (recorder node)
    ground_truth: bool = False  # viewer stream (/ground_truth/markers, /ground_truth/arena), recorded with record
    startup_timeout: float = 120.0  # wall s for the controller to find the biobots
    run_timeout: float | None = None  # wall s for the whole run; None = 120 + 2 x duration
    end_grace: float = 60.0  # wall s after the emulator ended to get the last barcodes
    stop_timeouts: tuple[float, float] = (10.0, 5.0)  # wall s after SIGINT, after SIGTERM
    progress_period: float = 1.0  # wall s between progress lines (0 = none)
    figures: bool = True
    extra: dict = field(default_factory=dict)  # {"emulator": {...}, "base_station": {...}, "controller": {...}}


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


@dataclass
class Child:
    name: str
    cmd: list[str]
    out_path: Path
    err_path: Path
    proc: subprocess.Popen | None = None
    code: int | None = None

    def start(self, env: dict) -> None:
        with open(self.out_path, "wb") as out, open(self.err_path, "wb") as err:
            # own process group: a terminal Ctrl-C reaches the launcher only, which stops us in order
            self.proc = subprocess.Popen(self.cmd, stdout=out, stderr=err, stdin=subprocess.DEVNULL, env=env,
                                         process_group=0)

    def poll(self) -> int | None:
        if self.proc is not None and self.code is None:
            self.code = self.proc.poll()
        return self.code

    def signal(self, sig) -> None:
        if self.proc is not None and self.poll() is None:
            try:
                self.proc.send_signal(sig)
            except ProcessLookupError:
                pass

    def stderr_tail(self, lines: int = 15) -> str:
        try:
            text = self.err_path.read_text(errors="replace").splitlines()
        except OSError:
            return ""
        return "\n".join(text[-lines:])


def _node_cmd(module: str, params: dict) -> list[str]:
    return [sys.executable, "-m", "swarm_topo_ros.launch.child", module, *ros_args(params)]


def build_children(opt: LaunchOptions, sc: Scenario, out: Path) -> list[Child]:
    logs = out / "logs"
    emu = {"arena": sc.arena, "agents": sc.agents, "seed": int(opt.seed), "duration": float(sc.duration),
           "tau_exit": float(sc.first_tau_exit), "realtime_factor": float(opt.realtime_factor),
           "dt": float(opt.dt), "controller_hold": True, "max_lead": MAX_LEAD_PERIODS * float(opt.barcode_period),
           "min_tag_subscribers": 2 if opt.record else 1,
           # base station + this launcher's monitor (+ recorder): a monitor matched late
           # missed every status of a short run
           "min_status_subscribers": 3 if opt.record else 2, "log_period": 50.0,
           # evaluation only: positions for the summary's explored-region truth (never read by the base station)
           "ground_truth_period": float(EXPLORED.sample_period),
           "timing_file": str((logs / "emulator_timing.json").resolve())}
    base = {"barcode_period": float(opt.barcode_period), "seed": int(opt.seed), "use_sim_time": True}
    # emulator, base station and this launcher's monitor (+ recorder) must see every phase message
    ctl = {"agents": sc.agents, "use_sim_time": True, "startup_timeout": float(opt.startup_timeout),
           "min_phase_subscribers": 4 if opt.record else 3,
           "timing_file": str((logs / "controller_timing.json").resolve())}
    ctl_module = "swarm_topo_ros.nodes.controller"
    if sc.adaptive is None:
        ctl["schedule_file"] = str(out / "schedule.yaml")
    else:
        ctl_module = "swarm_topo_ros.nodes.adaptive_controller"
        ctl["barcode_period"] = float(opt.barcode_period)
        ctl.update({f"adaptive.{k}": list(v) if isinstance(v, tuple) else v for k, v in asdict(sc.adaptive).items()})
    rec = {"bag": str(Path(opt.record).resolve())} if opt.record else {}
    if opt.ground_truth:  # evaluation only; off, the command lines are those of a run without it
        emu["publish_ground_truth"] = True
        rec["ground_truth"] = True
    for d, key in ((emu, "emulator"), (base, "base_station"), (ctl, "controller")):
        d.update(opt.extra.get(key, {}))
    specs = []
    if opt.record:
        specs.append(("recorder", "swarm_topo_ros.nodes.recorder", rec))
    specs += [("base_station", "swarm_topo_ros.nodes.base_station", base),
              ("controller", ctl_module, ctl),
              ("emulator", "swarm_topo_ros.nodes.emulator", emu)]
    return [Child(name, _node_cmd(mod, params), logs / f"{name}.out", logs / f"{name}.err")
            for name, mod, params in specs]


def child_env(domain_id: int, out: Path) -> dict:
    env = dict(os.environ)
    env["ROS_DOMAIN_ID"] = str(domain_id)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["ROS_LOG_DIR"] = str((out / "ros_log").resolve())
    env["PYTHONUNBUFFERED"] = "1"
    env["PYTHONPATH"] = os.pathsep.join([str(PACKAGE_PARENT), *filter(None, [env.get("PYTHONPATH")])])
    return env


def stop_children(children: list[Child], timeouts: tuple[float, float], log) -> None:
    """SIGINT, then SIGTERM, then SIGKILL after ``timeouts`` wall s; the recorder only after the others."""
    groups = [[c for c in children if c.name != "recorder"], [c for c in children if c.name == "recorder"]]
    for group in groups:
        for sig, wait in ((signal.SIGINT, timeouts[0]), (signal.SIGTERM, timeouts[1]), (signal.SIGKILL, 5.0)):
            alive = [c for c in group if c.poll() is None]
            if not alive:
                break
            if sig != signal.SIGINT:
                log(f"{', '.join(c.name for c in alive)} still running: {signal.Signals(sig).name}")
            for c in alive:
                c.signal(sig)
            end = time.monotonic() + wait
            while time.monotonic() < end and any(c.poll() is None for c in alive):
                time.sleep(0.02)


def launch(opt: LaunchOptions, log=None) -> int:
    """Run the graph (see the module docstring); returns the exit code."""
    log = log or (lambda s: print(s, file=sys.stderr, flush=True))
    try:
        sc = resolve_scenario(opt)
    except LaunchError as exc:
        log(f"swarm-topo run: {exc}")
        return 2
    if opt.record is not None:
        if not RECORDER_MODULE.exists():
            log(f"swarm-topo run: --record needs the recorder node ({RECORDER_MODULE}), which is not installed")
            return 2
        if Path(opt.record).exists():
            log(f"swarm-topo run: --record {opt.record}: the bag directory already exists")
            return 2
    try:
        domain_id = opt.domain_id if opt.domain_id is not None else int(os.environ.get("ROS_DOMAIN_ID", "0") or 0)
    except ValueError:
        log(f"swarm-topo run: ROS_DOMAIN_ID={os.environ.get('ROS_DOMAIN_ID')!r} in the environment is not an "
            "integer (or give --domain-id)")
        return 2
    if not 0 <= domain_id <= 232:
        log(f"swarm-topo run: --domain-id (or $ROS_DOMAIN_ID) must be in 0..232, got {domain_id}")
        return 2
    out = Path(opt.out)
    (out / "logs").mkdir(parents=True, exist_ok=True)
    (out / "ros_log").mkdir(exist_ok=True)
    for name in ("emulator_timing.json", "controller_timing.json"):  # never an earlier run's
        (out / "logs" / name).unlink(missing_ok=True)
    if sc.adaptive is None:
        sched.dump_yaml(sc.phases, out / "schedule.yaml")
    children = build_children(opt, sc, out)
    env = child_env(domain_id, out)
    duration = sc.duration
    run_timeout = opt.run_timeout if opt.run_timeout is not None else 120.0 + 2.0 * duration
    what = f"{len(sc.phases)} phases" if sc.adaptive is None else "adaptive phases"
    log(f"run {sc.name}: {sc.agents} agents on {sc.arena}, {what}, {duration:g} s of sim time at most, "
        f"domain {domain_id}, output {out}" + (f" ({'; '.join(sc.notes)})" if sc.notes else ""))

    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    from swarm_topo_ros.nodes.run_monitor import RunMonitorNode

    stop = {"sig": None}

    def on_signal(signum, _frame):
        stop["sig"] = signum

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    os.environ.setdefault("ROS_LOG_DIR", str(out / "ros_log"))
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    wall0 = time.monotonic()
    ctx = mon = ex = None
    status, problems, code = "incomplete", [], 1
    step_t0 = step_t1 = None
    emu_done_at = None
    try:
        for c in children:
            c.start(env)
        ctx = rclpy.Context()
        rclpy.init(context=ctx, domain_id=domain_id, signal_handler_options=SignalHandlerOptions.NO)
        mon = RunMonitorNode(context=ctx)
        # One low-rate node: the SingleThreadedExecutor takes every queued message; the
        # EventsExecutor of rclpy 7.1 left statuses of a burst untaken at the end of short runs.
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(mon)
        # adaptive: the phases are those the controller published (not known in advance)
        names = [p.name for p in sc.phases] if sc.adaptive is None else None
        next_progress = time.monotonic()
        while True:
            ex.spin_once(timeout_sec=0.05)
            now = time.monotonic()
            if step_t0 is None and mon.sim_time:
                step_t0 = now
            if mon.complete(names):
                step_t1 = step_t1 or now
                status, code = "complete", 0
                break
            if stop["sig"] is not None:
                status, code = "interrupted", 130
                problems.append(f"stopped by {signal.Signals(stop['sig']).name}")
                break
            dead = [c for c in children if c.poll() is not None and not (c.name == "emulator" and c.code == 0)]
            if dead:
                for c in dead:
                    problems.append(f"{c.name} exited with code {c.code} before the end of the run")
                    log(f"ERROR: {c.name} died (exit code {c.code}); last lines of {c.err_path}:\n{c.stderr_tail()}")
                status = "child died"
                break
            emu = next(c for c in children if c.name == "emulator")
            if emu.code == 0 and emu_done_at is None:
                emu_done_at = now
                step_t1 = now
            if emu_done_at is not None and now - emu_done_at > opt.end_grace:
                missing = [p.name for p in phases_ran(sc, mon) if p.name not in mon.phase_end]
                problems.append(f"emulator ended {opt.end_grace:g} s ago but no phase-end barcode for "
                                f"{', '.join(missing) or '-'}" + ("" if mon.finished else "; controller not finished"))
                status = "stalled"
                break
            if now - wall0 > run_timeout:
                problems.append(f"wall timeout {run_timeout:g} s at sim t = {mon.sim_time}")
                status = "timeout"
                break
            if opt.progress_period > 0 and now >= next_progress:
                log(f"[{now - wall0:6.1f} s] {mon.progress_line()}")
                next_progress = now + opt.progress_period
        # drain what is still in flight for the monitor
        end = time.monotonic() + 0.2
        while time.monotonic() < end:
            ex.spin_once(timeout_sec=0.02)
    finally:
        wall = time.monotonic() - wall0
        stop_children(children, opt.stop_timeouts, log)
        for c in children:
            if c.poll() not in (0, None, -signal.SIGINT, -signal.SIGTERM, 130) and status == "complete":
                log(f"note: {c.name} exited with code {c.code} at shutdown (see {c.err_path})")
        for s, h in old.items():
            signal.signal(s, h)
    step_wall_launcher = (step_t1 - step_t0) if (step_t0 is not None and step_t1 is not None) else None
    emu_timing = read_timing(out / "logs" / "emulator_timing.json")
    timing = {"startup_s": startup_summary(wall0, emu_timing, read_timing(out / "logs" / "controller_timing.json")),
              "step_wall_s": step_wall(emu_timing),
              "barcode_latency_s": barcode_latency_summary(mon.barcode_latencies() if mon is not None else [])}
    summary = build_summary(opt, sc, mon, wall_time=wall, step_wall=step_wall_launcher, status=status,
                            problems=problems, domain_id=domain_id, max_lead=MAX_LEAD_PERIODS * opt.barcode_period,
                            timing=timing)
    from swarm_topo_ros.cli.common import write_json

    write_json(out / "summary.json", summary)
    if opt.figures and mon is not None:
        try:
            fig = plot_phase_barcodes(summary, out / "barcodes.png")
            if fig:
                summary["figures"] = [str(fig)]
                write_json(out / "summary.json", summary)
        except Exception as exc:  # a figure must not hide the run's result
            log(f"warning: barcode figure failed: {exc!r}")
    if ex is not None:
        ex.shutdown()
    if mon is not None:
        mon.destroy_node()
    if ctx is not None:
        rclpy.try_shutdown(context=ctx)
    for p in problems:
        log(f"problem: {p}")
    log(f"{status}: {summary['sim_time_s']:g} s of sim time in {wall:.1f} s wall "
        f"({summary['realtime_factor'] or 0:.1f}x real time overall"
        + (f", {summary['realtime_factor_stepping']:.1f}x while stepping" if summary["realtime_factor_stepping"]
           else "") + f"); tags published {summary['tags_published']}, received {summary['tags_received']}; "
        + format_timing(summary))
    return code


def options_dict(opt: LaunchOptions) -> dict:
    return {k: (str(v) if isinstance(v, Path) else v) for k, v in asdict(opt).items()}
