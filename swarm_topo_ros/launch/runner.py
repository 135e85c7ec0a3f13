"""Launch a run of the node graph as separate processes, watch it, stop it, summarise it.

:func:`launch` starts (each its own process, ``python -m swarm_topo_ros.launch.child MODULE --ros-args -p ...``)

- the emulator with its N biobot nodes (``controller_hold``, ``max_lead`` =
  1.5 barcode periods, ``min_tag_subscribers`` / ``min_status_subscribers``
  = the readers of ``/encounter_tags`` / ``/swarm/status`` among the
  launched nodes and the run monitor, as ``docs/ros_graph.md`` says the
  launcher sets them; ``launch/prepare.py`` counts them);
- the base station;
- the controller, with the resolved schedule written to ``OUT/schedule.yaml``
  (``controller="schedule"``), or the adaptive controller
  (``nodes/adaptive_controller.py``, ``controller="adaptive"``), which ends
  phases from the barcodes, with ``adaptive.*`` parameters; both wait for
  ``min_phase_subscribers`` = the readers of ``/controller/phase``;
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
``finished`` message and a phase-end barcode for every phase have arrived
(and, with ``record``, the recorder's ``/recorder/status`` says its bag
holds every tag of the last ``/swarm/status``).
Then (or on Ctrl-C / SIGTERM, a child that died, or the wall timeout) every
child gets SIGINT, then SIGTERM, then SIGKILL after timeouts (the recorder
last, so it drains what the others sent).  ``OUT/summary.json`` and
``OUT/barcodes.png`` are written whenever a monitor was up.  A recorded
run's bag is read back once the recorder has closed it
(:func:`~swarm_topo_ros.launch.bag_check.check_bag`): a bag short of the
published tags (or barcodes) makes a complete run ``bag incomplete``, exit
code 1, with the counts under ``problems`` and in ``summary.json``'s ``bag``.

The emulator and the controller write their start-up times to
``OUT/logs/emulator_timing.json`` / ``controller_timing.json`` (their
``timing_file`` parameter); ``summary.json`` gets ``startup_s`` (per stage),
``step_wall_s`` and ``barcode_latency_s`` from them and from the monitor
(``launch/timing.py``), and the last printed line shows them.

The steps: :func:`~swarm_topo_ros.launch.prepare.prepare` (options -> child
specs, output directory, schedule; no process yet), :func:`supervise` (start
the children and the monitor, watch them), :func:`stop_run` and
:func:`finish` (stop the children, collect the results, write the summary).

Exit code: 0 complete; 1 a child died, the run stalled or timed out, the
bag is short, or tags no status accounts for were admitted (status
"contaminated": forged pairs on the domain); 2 bad options; 130 interrupted.
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from swarm_topo_ros.jsonio import write_json
from swarm_topo_ros.launch.bag_check import check_bag
from swarm_topo_ros.launch.memory import MemoryLog
from swarm_topo_ros.launch.options import LaunchOptions, options_dict
from swarm_topo_ros.launch.prepare import ChildSpec, RunPlan, child_specs, prepare, ros_args
from swarm_topo_ros.launch.scenario import (
    CONTROLLERS,
    SCENARIOS,
    LaunchError,
    RunScenario,
    adaptive_params,
    resolve_scenario,
)
from swarm_topo_ros.launch.summary import build_summary, phase_table, phases_ran, plot_phase_barcodes
from swarm_topo_ros.launch.timing import (
    barcode_latency_summary,
    clock_dropped,
    format_timing,
    read_timing,
    startup_summary,
    step_wall,
)

__all__ = ["CONTROLLERS", "SCENARIOS", "LaunchError", "LaunchOptions", "RunScenario", "adaptive_params",
           "build_children", "build_summary", "finish", "launch", "options_dict", "phase_table",
           "plot_phase_barcodes", "prepare", "resolve_scenario", "ros_args", "stop_run", "supervise"]


@dataclass
class Child:
    """A started (or to be started) node process: its command line, log files, process and exit code.

    ``cpu_s``: user + system CPU s of the process over its whole life (its reaped children, such as the
    base station's estimate worker, included), from ``wait4`` once it has ended (None before, or where
    ``os.wait4`` does not exist).  ``signalled_at`` / ``ended_at``: ``time.monotonic()`` s of the first
    stop signal sent and of the exit seen (None: not yet).
    """

    name: str
    cmd: list[str]
    out_path: Path
    err_path: Path
    proc: subprocess.Popen | None = None
    code: int | None = None
    cpu_s: float | None = None
    signalled_at: float | None = None
    ended_at: float | None = None

    @property
    def stop_s(self) -> float | None:
        """Wall s from the first stop signal to the exit (0.0: it had ended before; None: not stopped)."""
        if self.ended_at is None:
            return None
        return 0.0 if self.signalled_at is None else max(0.0, self.ended_at - self.signalled_at)

    @classmethod
    def from_spec(cls, spec: ChildSpec, logs: Path) -> Child:
        """The process of ``spec``, its stdout/stderr to ``logs/NAME.out`` / ``NAME.err``."""
        return cls(spec.name, spec.cmd, logs / f"{spec.name}.out", logs / f"{spec.name}.err")

    def start(self, env: dict) -> None:
        with open(self.out_path, "wb") as out, open(self.err_path, "wb") as err:
            # own process group: a terminal Ctrl-C reaches the launcher only, which stops us in order
            self.proc = subprocess.Popen(self.cmd, stdout=out, stderr=err, stdin=subprocess.DEVNULL, env=env,
                                         process_group=0)

    def poll(self) -> int | None:
        if self.proc is not None and self.code is None:
            if not hasattr(os, "wait4"):
                self.code = self.proc.poll()
                if self.code is not None:
                    self.ended_at = time.monotonic()
                return self.code
            try:
                pid, status, usage = os.wait4(self.proc.pid, os.WNOHANG)
            except ChildProcessError:  # reaped elsewhere
                self.code = self.proc.poll()
                if self.code is not None:
                    self.ended_at = time.monotonic()
                return self.code
            if pid:
                self.ended_at = time.monotonic()
                self.proc.returncode = os.waitstatus_to_exitcode(status)  # Popen.poll/wait then return it
                self.code = self.proc.returncode
                self.cpu_s = usage.ru_utime + usage.ru_stime
        return self.code

    def signal(self, sig) -> None:
        if self.proc is not None and self.poll() is None:
            if self.signalled_at is None:
                self.signalled_at = time.monotonic()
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


def build_children(opt: LaunchOptions, sc: RunScenario, out: Path) -> list[Child]:
    """The node processes of a run (not started), in start order (:func:`.prepare.child_specs`)."""
    return [Child.from_spec(spec, out / "logs") for spec in child_specs(opt, sc, out)]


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
            # poll every child each time round (not any(), which stops at the first alive one): each exit
            # time is seen within 20 ms (summary.json stop_s)
            while time.monotonic() < end and [c for c in alive if c.poll() is None]:
                time.sleep(0.02)


@dataclass
class RunState:
    """What :func:`supervise` started and found, for :func:`stop_run` and :func:`finish`."""

    children: list[Child]
    status: str = "incomplete"  # complete, interrupted, child died, stalled, timeout, bag incomplete
    code: int = 1  # the exit code
    problems: list[str] = field(default_factory=list)
    wall0: float | None = None  # time.monotonic() just before the children were started (None: never)
    wall: float = 0.0  # wall s from wall0 to the stop
    step_t0: float | None = None  # monotonic s: the monitor saw the first sim time
    step_t1: float | None = None  # monotonic s: the emulator ended, or the run was complete
    emu_done_at: float | None = None  # monotonic s: the emulator was seen ended (exit code 0)
    stop_signal: int | None = None  # SIGINT / SIGTERM received by the launcher
    old_handlers: dict = field(default_factory=dict)
    ctx: Any = None  # the monitor's rclpy context, node and executor (None until up)
    mon: Any = None
    ex: Any = None
    memory: MemoryLog = field(default_factory=MemoryLog)  # resident MB of every process over sim time


def supervise(plan: RunPlan, opt: LaunchOptions, run: RunState, log) -> None:
    """Start the children and the run monitor and watch them until the run is complete or must stop.

    Catches SIGINT / SIGTERM (restored by :func:`stop_run`).  Ends with
    ``run.status`` / ``run.code``: ``complete`` (0) when the monitor has the
    controller's ``finished`` message and every phase's phase-end barcode;
    ``interrupted`` (130) on a signal; ``child died`` (1; any child but an
    emulator that exited 0: named, with the tail of its stderr);
    ``stalled`` (1) ``opt.end_grace`` wall s after the emulator ended without
    every phase-end barcode; ``timeout`` (1) after ``plan.run_timeout`` wall
    s; and a problem line in ``run.problems`` for each but ``complete``.
    A progress line every ``opt.progress_period`` wall s.  The children are
    left running.
    """
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    from swarm_topo_ros.nodes.run_monitor import RunMonitorNode

    def on_signal(signum, _frame):
        run.stop_signal = signum

    run.old_handlers = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    os.environ.setdefault("ROS_LOG_DIR", str(plan.out / "ros_log"))
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    run.wall0 = time.monotonic()
    for c in run.children:
        c.start(plan.env)
    run.ctx = rclpy.Context()
    rclpy.init(context=run.ctx, domain_id=plan.domain_id, signal_handler_options=SignalHandlerOptions.NO)
    # the ground-truth frames go to a file, so the launcher's memory stays flat however long the run
    run.mon = RunMonitorNode(context=run.ctx, frames_file=plan.out / "logs" / "ground_truth_frames.f64")
    # One low-rate node: the SingleThreadedExecutor takes every queued message; the
    # EventsExecutor of rclpy 7.1 left statuses of a burst untaken at the end of short runs.
    run.ex = SingleThreadedExecutor(context=run.ctx)
    run.ex.add_node(run.mon)
    next_progress = time.monotonic()
    while True:
        run.ex.spin_once(timeout_sec=0.05)
        now = time.monotonic()
        if _run_ended(plan, opt, run, now, log):
            break
        if opt.progress_period > 0 and now >= next_progress:
            log(f"[{now - run.wall0:6.1f} s] {run.mon.progress_line()}")
            next_progress = now + opt.progress_period
        run.memory.maybe_sample(run.mon.sim_time, {c.name: c.proc.pid for c in run.children
                                                   if c.proc is not None and c.code is None}, now)
    # drain what is still in flight for the monitor
    end = time.monotonic() + 0.2
    while time.monotonic() < end:
        run.ex.spin_once(timeout_sec=0.02)


def _run_ended(plan: RunPlan, opt: LaunchOptions, run: RunState, now: float, log) -> bool:
    """One look at the run, at monotonic time ``now``: whether to stop (``run.status``, ``run.code`` and
    ``run.problems`` then say why).  In this order: complete, signal, dead child, (the emulator ended: the
    stepping ends) stalled, timeout."""
    mon = run.mon
    if run.step_t0 is None and mon.sim_time:
        run.step_t0 = now
    done = mon.complete(plan.phase_names)
    if done:
        run.step_t1 = run.step_t1 or now
    if done and (opt.record is None or mon.recorder_caught_up()):  # a recorded run: the bag has it all too
        run.status, run.code = "complete", 0
        return True
    if run.stop_signal is not None:
        run.status, run.code = "interrupted", 130
        run.problems.append(f"stopped by {signal.Signals(run.stop_signal).name}")
        return True
    dead = [c for c in run.children if c.poll() is not None and not (c.name == "emulator" and c.code == 0)]
    if dead:
        for c in dead:
            run.problems.append(f"{c.name} exited with code {c.code} before the end of the run")
            log(f"ERROR: {c.name} died (exit code {c.code}); last lines of {c.err_path}:\n{c.stderr_tail()}")
        run.status = "child died"
        return True
    emu = next(c for c in run.children if c.name == "emulator")
    if emu.code == 0 and run.emu_done_at is None:
        run.emu_done_at = now
        run.step_t1 = now
    if run.emu_done_at is not None and now - run.emu_done_at > opt.end_grace:
        missing = [p.name for p in phases_ran(plan.scenario, mon) if p.name not in mon.phase_end]
        if done:  # everything but the bag
            run.problems.append(f"emulator ended {opt.end_grace:g} s ago but the bag is behind: "
                                f"{mon.recorder_line()}")
        else:
            run.problems.append(f"emulator ended {opt.end_grace:g} s ago but no phase-end barcode for "
                                f"{', '.join(missing) or '-'}" + ("" if mon.finished else "; controller not finished"))
        run.status = "stalled"
        return True
    if run.wall0 is not None and now - run.wall0 > plan.run_timeout:
        run.problems.append(f"wall timeout {plan.run_timeout:g} s at sim t = {mon.sim_time}")
        run.status = "timeout"
        return True
    return False


def stop_run(opt: LaunchOptions, run: RunState, log) -> None:
    """The first half of the finish step, also after an error: stop the children (:func:`stop_children`; the
    recorder last), note a child's unusual exit code of a complete run, give the signals back."""
    try:
        if run.wall0 is None:  # nothing started
            return
        run.wall = time.monotonic() - run.wall0
        stop_children(run.children, opt.stop_timeouts, log)
        for c in run.children:
            if c.poll() not in (0, None, -signal.SIGINT, -signal.SIGTERM, 130) and run.status == "complete":
                log(f"note: {c.name} exited with code {c.code} at shutdown (see {c.err_path})")
    finally:
        for s, h in run.old_handlers.items():
            signal.signal(s, h)


def finish(plan: RunPlan, opt: LaunchOptions, run: RunState, log) -> int:
    """The rest of the finish step: collect the results, write the summary, shut the monitor down; the exit code.

    Reads the emulator's and the controller's timing files, builds
    ``OUT/summary.json`` (:func:`~swarm_topo_ros.launch.summary.build_summary`)
    and, with ``opt.figures`` and a monitor, ``OUT/barcodes.png`` (a failed
    figure is a warning), then logs the problems and the last line (status,
    sim and wall time, real-time factors, tag counts, start-up and latency).
    """
    out, mon = plan.out, run.mon
    bag_counts = None
    if opt.record is not None and run.wall0 is not None and mon is not None:
        bag_counts, bag_problems = check_bag(opt.record, mon.tags_published, mon.n_barcodes)
        run.problems.extend(bag_problems)
        if bag_problems and run.status == "complete":
            run.status, run.code = "bag incomplete", 1
    if mon is not None and mon.poses_malformed:  # evaluation only: the truth lacks those samples
        run.problems.append(f"{mon.poses_malformed} /ground_truth/poses messages were not PoseArrays of the "
                            "expected layout and were dropped")
    if mon is not None and mon.tags_excess and run.status == "complete":
        # forged two-sided pairs got past corroboration: the barcodes whose windows hold them say
        # undetermined ("tags not accounted for by the swarm"), and the run is not a clean one
        run.status, run.code = "contaminated", 1
    step_wall_launcher = (run.step_t1 - run.step_t0) if (run.step_t0 is not None and run.step_t1 is not None) \
        else None
    emu_timing = read_timing(out / "logs" / "emulator_timing.json")
    ctl_timing = read_timing(out / "logs" / "controller_timing.json")
    dropped = clock_dropped(ctl_timing)
    if dropped:
        run.problems.append(f"the controller dropped {dropped} sim-time stamps that the emulator cannot have "
                            "sent (a foreign /clock or /swarm/status on this domain; docs/ros_graph.md)")
    timing = {"startup_s": startup_summary(run.wall0, emu_timing, ctl_timing),
              "step_wall_s": step_wall(emu_timing),
              "barcode_latency_s": barcode_latency_summary(mon.barcode_latencies() if mon is not None else []),
              # what each process used over its life (2 cores: the sum over the wall time is the load)
              "cpu_s": {**{c.name: None if c.cpu_s is None else round(c.cpu_s, 2) for c in run.children},
                        "launcher": round(time.process_time(), 2)},
              # wall s from each child's stop signal to its exit (0: it had ended on its own)
              "stop_s": {c.name: None if c.stop_s is None else round(c.stop_s, 2) for c in run.children},
              # resident MB of each process (and its own children) over the run (launch/memory.py)
              "memory_mb": run.memory.summary()}
    summary = build_summary(opt, plan.scenario, mon, wall_time=run.wall, step_wall=step_wall_launcher,
                            status=run.status, problems=run.problems, domain_id=plan.domain_id,
                            max_lead=plan.max_lead, timing=timing)
    summary["clock_dropped"] = (ctl_timing or {}).get("clock_dropped")
    if bag_counts is not None:
        summary["bag"] = bag_counts
    write_json(out / "summary.json", summary)
    write_json(out / "logs" / "memory.json", {"samples": [{"sim_time_s": t, "mb": mb} for t, mb in run.memory.samples]})
    if opt.figures and mon is not None:
        try:
            fig = plot_phase_barcodes(summary, out / "barcodes.png")
            if fig:
                summary["figures"] = [str(fig)]
                write_json(out / "summary.json", summary)
        except Exception as exc:  # a figure must not hide the run's result
            log(f"warning: barcode figure failed: {exc!r}")
    if run.ex is not None:
        run.ex.shutdown()
    if mon is not None:
        mon.destroy_node()
    if run.ctx is not None:
        import rclpy

        rclpy.try_shutdown(context=run.ctx)
    for p in run.problems:
        log(f"problem: {p}")
    log(f"{run.status}: {summary['sim_time_s']:g} s of sim time in {run.wall:.1f} s wall "
        f"({summary['realtime_factor'] or 0:.1f}x real time overall"
        + (f", {summary['realtime_factor_stepping']:.1f}x while stepping" if summary["realtime_factor_stepping"]
           else "") + f"); tags published {summary['tags_published']}, received {summary['tags_received']}; "
        + format_timing(summary))
    return run.code


def launch(opt: LaunchOptions, log=None) -> int:
    """Run the graph (see the module docstring); returns the exit code.

    :func:`~swarm_topo_ros.launch.prepare.prepare` (bad options: exit code 2,
    nothing started), :func:`supervise`, then :func:`stop_run` (whatever
    happened) and :func:`finish`.
    """
    log = log or (lambda s: print(s, file=sys.stderr, flush=True))
    try:
        plan = prepare(opt)
    except LaunchError as exc:
        log(f"swarm-topo run: {exc}")
        return 2
    log(plan.headline())
    run = RunState([Child.from_spec(spec, plan.out / "logs") for spec in plan.children])
    try:
        supervise(plan, opt, run, log)
    finally:
        stop_run(opt, run, log)
    return finish(plan, opt, run, log)
