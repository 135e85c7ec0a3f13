"""What a launched run is: arena, swarm size, and the schedule or the adaptive controller's parameters.

:func:`resolve_scenario` turns ``LaunchOptions`` (``options.py``) into a
:class:`RunScenario`, or raises :class:`LaunchError` (exit code 2) on a bad
combination.  No rclpy here.  (The accuracy study's offline experiment is a
different thing: :class:`swarm_topo_ros.study.scenarios.StudyScenario`.)
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from swarm_topo_ros.control import schedule as sched
from swarm_topo_ros.control.adaptive import AdaptiveParams
from swarm_topo_ros.defaults import (
    LIMITS,
    MOTION_TAU_EXIT,
    PAPER_CASES,
    ROS,
    TABLE_II_AGENTS,
    TABLE_II_PAPER_BETTI,
    TABLE_II_PHASES,
    Phase,
)
from swarm_topo_ros.timebase import MATCH_TOL, TIME_TOL

SCENARIOS = ("switching", "case1", "case2", "case3", "case4")
CONTROLLERS = ("schedule", "adaptive")


class LaunchError(ValueError):
    """Options that cannot be launched (exit code 2)."""


#: Largest ROS domain id whose DDS ports fit in 16 bits (as ``swarm-topo run --domain-id`` takes).
MAX_DOMAIN_ID = 232
#: ROS integer parameters are int64 (the seed goes to the emulator and base station as one).
MAX_SEED = 2**63 - 1


def _is_int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def check_options(opt) -> None:
    """:class:`LaunchError` naming the option (as ``swarm-topo run`` spells it) for a value no run can take.

    Called before anything is started, so a bad value never starts a process:
    agents >= 2 (an encounter needs two), seed 0..2**63-1 (numpy seed, ROS
    int64), duration / dt / barcode period / timeouts finite and > 0 (nan and
    inf too: a launched run needs an end), realtime factor finite and >= 0,
    domain id 0..232, duration at least one dt, ground truth a bool.
    """
    def bad(option: str, want: str, got) -> LaunchError:
        return LaunchError(f"{option} must be {want}, got {got!r}")

    if opt.agents is not None and not (_is_int(opt.agents) and opt.agents >= 2):
        raise bad("--agents", "an integer >= 2 (an encounter needs two biobots)", opt.agents)
    limit = getattr(opt, "max_biobots", ROS.max_graph_biobots)
    if not (_is_int(limit) and limit >= 2):
        raise bad("--max-biobots", "an integer >= 2", limit)
    if opt.agents is not None and opt.agents > limit:
        raise LaunchError(
            f"--agents {opt.agents} is more than the node graph is known to carry here (--max-biobots {limit}): "
            "on 2 cores, 1000 biobots on 4 tag shards completed lossless at 1.7-2.0 x real time, and larger "
            "swarms were not tried (docs/ros_graph.md, 'Swarm size'). Run the same swarm offline (swarm-topo "
            "simulate / estimate / study), or pass --max-biobots to try anyway")
    if not (_is_int(opt.seed) and 0 <= opt.seed <= MAX_SEED):
        raise bad("--seed", f"an integer in 0..{MAX_SEED}", opt.seed)
    positive = {"--dt": opt.dt, "--barcode-period": opt.barcode_period, "--duration": opt.duration,
                "--timeout": opt.run_timeout}
    for option, value in positive.items():
        if value is not None and not (_is_number(value) and math.isfinite(value) and value > 0):
            raise bad(option, "a finite number of seconds > 0", value)
    if opt.duration is not None and opt.duration > LIMITS.max_sim_duration:
        raise bad("--duration", f"at most {LIMITS.max_sim_duration:g} s of sim time (one day; defaults.LIMITS)",
                  opt.duration)
    if opt.run_timeout is not None and opt.run_timeout > LIMITS.max_wall_timeout:
        raise bad("--timeout", f"at most {LIMITS.max_wall_timeout:g} s (one week; defaults.LIMITS)", opt.run_timeout)
    rf = opt.realtime_factor
    if not (_is_number(rf) and math.isfinite(rf) and rf >= 0):
        raise bad("--realtime-factor", "a finite number >= 0 (0 = as fast as possible)", rf)
    if opt.domain_id is not None and not (_is_int(opt.domain_id) and 0 <= opt.domain_id <= MAX_DOMAIN_ID):
        raise bad("--domain-id", f"a ROS domain id in 0..{MAX_DOMAIN_ID}", opt.domain_id)
    for name in ("startup_timeout", "end_grace", "progress_period"):
        value = getattr(opt, name)
        if not (_is_number(value) and math.isfinite(value) and value >= 0):
            raise bad(f"LaunchOptions.{name}", "a finite number of seconds >= 0", value)
    if not isinstance(getattr(opt, "ground_truth", False), bool):
        raise bad("--ground-truth", "true or false", opt.ground_truth)
    shards = getattr(opt, "tag_shards", None)
    if shards is not None and not (_is_int(shards) and shards >= 1):
        raise bad("--tag-shards", "an integer >= 1", shards)
    if opt.duration is not None and opt.duration < opt.dt - 1e-12:
        raise LaunchError(f"--duration {opt.duration:g} s is shorter than one time step (--dt {opt.dt:g} s)")


@dataclass(frozen=True)
class RunScenario:
    """What ``swarm-topo run`` launches: arena, swarm size, and the schedule or the adaptive parameters."""

    name: str
    arena: str
    agents: int
    phases: tuple[Phase, ...]  # the schedule; () for the adaptive controller
    paper: tuple[tuple[int, int], ...] | None  # per phase, when comparable to the paper
    notes: tuple[str, ...] = ()
    controller: str = "schedule"
    adaptive: AdaptiveParams | None = None  # the adaptive controller's parameters
    barcode_period: float = ROS.barcode_period  # s

    @property
    def duration(self) -> float:
        """Sim time the emulator may run, s: the schedule's end, or the adaptive run's longest
        (``max_duration`` rounded up to a barcode time, where the last decision is taken)."""
        if self.adaptive is None:
            return self.phases[-1].t_end
        k = math.ceil(self.adaptive.max_duration / self.barcode_period - TIME_TOL)
        return round(k * self.barcode_period, 9)

    @property
    def first_tau_exit(self) -> float:
        """tau_exit of the first phase, s."""
        if self.adaptive is None:
            return self.phases[0].tau_exit
        return MOTION_TAU_EXIT[self.adaptive.sequence[0]]


def _round_to(x: float, dt: float) -> float:
    return round(round(x / dt) * dt, 9)


def resolve_scenario(opt) -> RunScenario:
    """The arena, swarm size and schedule of a run; :class:`LaunchError` on a bad value or combination."""
    check_options(opt)
    if opt.scenario not in SCENARIOS:
        raise LaunchError(f"unknown scenario {opt.scenario!r} (known: {', '.join(SCENARIOS)})")
    if opt.controller not in CONTROLLERS:
        raise LaunchError(f"unknown controller {opt.controller!r} (known: {', '.join(CONTROLLERS)})")
    if opt.controller == "adaptive":
        return _resolve_adaptive(opt)
    if opt.adaptive:
        raise LaunchError("adaptive parameters given, but the controller is 'schedule' (use --controller adaptive)")
    notes = []
    paper: tuple[tuple[int, int], ...] | None
    if opt.scenario == "switching":
        arena, agents, paper = "d3", TABLE_II_AGENTS, TABLE_II_PAPER_BETTI
        phases = TABLE_II_PHASES
        if opt.duration is not None and opt.duration != phases[-1].t_end:
            k = opt.duration / phases[-1].t_end
            ends = [_round_to(p.t_end * k, opt.dt) for p in phases]
            phases = tuple(Phase(p.name, p.motion, 0.0 if i == 0 else ends[i - 1], ends[i])
                           for i, p in enumerate(phases))
            notes.append(f"Table II phases scaled by {k:g} to {opt.duration:g} s")
    else:
        case = PAPER_CASES[int(opt.scenario[-1])]
        arena, agents, paper = case.arena, case.agents, (case.paper_betti,)
        duration = case.duration if opt.duration is None else opt.duration
        phases = (Phase(opt.scenario, case.motion, 0.0, float(duration)),)
        if duration != case.duration:
            notes.append(f"duration {duration:g} s instead of {case.duration:g} s")
    if opt.duration is not None and opt.schedule is None:
        try:
            sched.validate(phases, "scaled to --duration")
        except sched.ScheduleError as exc:
            raise LaunchError(f"--duration {opt.duration:g} s is too short for the scenario's {len(phases)} "
                              f"phases on the --dt {opt.dt:g} s grid: {exc.problem}") from None
    if opt.schedule is not None:
        try:
            phases = sched.load_schedule(opt.schedule)
        except sched.ScheduleError as exc:
            raise LaunchError(str(exc)) from None
        if opt.duration is not None and abs(opt.duration - phases[-1].t_end) > TIME_TOL:
            raise LaunchError(f"--duration {opt.duration:g} s disagrees with the schedule {opt.schedule}, which "
                              f"ends at {phases[-1].t_end:g} s (leave --duration out)")
        paper = None
        notes.append(f"schedule from {opt.schedule}")
    if opt.arena is not None and opt.arena != arena:
        arena, paper = opt.arena, None
        notes.append(f"arena {opt.arena}")
    if opt.agents is not None and opt.agents != agents:
        notes.append(f"{opt.agents} agents instead of the paper's {agents}")
        agents = opt.agents
    if agents < 1:
        raise LaunchError(f"need at least one agent, got {agents}")
    if not math.isfinite(phases[-1].t_end):
        raise LaunchError("the last phase is open-ended (t_end = inf): a launched run needs an end")
    bad = sched.on_grid(phases, opt.dt)
    if bad:
        raise LaunchError("the emulator steps by dt and only stops on its grid: " + "; ".join(bad))
    return RunScenario(opt.scenario, arena, int(agents), tuple(phases), paper, tuple(notes))


def _same_kind(default, v) -> bool:
    """Whether ``v`` can stand for a field whose default is ``default`` (an int is fine for a float)."""
    if isinstance(default, bool) or isinstance(v, bool):
        return isinstance(default, bool) and isinstance(v, bool)
    if isinstance(default, tuple):
        return isinstance(v, tuple) and all(isinstance(x, str) for x in v)
    if isinstance(default, int):
        return isinstance(v, (int, float)) and float(v).is_integer()
    if isinstance(default, float):
        return isinstance(v, (int, float))
    return isinstance(v, type(default))


def adaptive_params(overrides: dict) -> AdaptiveParams:
    """``AdaptiveParams`` with ``overrides`` (field -> value, checked against the defaults' types)."""
    base = AdaptiveParams()
    known = {f.name for f in dataclasses.fields(AdaptiveParams)}
    values = {}
    for k, v in overrides.items():
        if k not in known:
            raise LaunchError(f"unknown adaptive parameter {k!r} (known: {', '.join(sorted(known))})")
        d = getattr(base, k)
        if not _same_kind(d, v):
            raise LaunchError(f"adaptive parameter {k}: expected {type(d).__name__} like {d!r}, got {v!r}")
        values[k] = v if isinstance(d, tuple) else type(d)(v)
    p = dataclasses.replace(base, **values)
    bad = [m for m in p.sequence if m not in MOTION_TAU_EXIT]
    if not p.sequence or bad:
        raise LaunchError(f"adaptive parameter sequence: {list(p.sequence)} (motions: {', '.join(MOTION_TAU_EXIT)})")
    if not (0 <= p.min_phase <= p.max_phase and p.min_phase <= p.max_phase_rw
            and 0 < p.max_duration <= LIMITS.max_sim_duration and p.stable_updates >= 1):
        raise LaunchError(f"adaptive parameters: need 0 <= min_phase <= max_phase and max_phase_rw, 0 < max_duration <= "
                          f"{LIMITS.max_sim_duration:g} s (defaults.LIMITS), stable_updates >= 1; got {p}")
    return p


def _resolve_adaptive(opt) -> RunScenario:
    """The adaptive switching run: the switching scenario's arena and swarm (or --arena/--agents)."""
    if opt.schedule is not None:
        raise LaunchError("--controller adaptive decides the phases itself: leave --schedule out")
    if opt.scenario != "switching":
        raise LaunchError(f"--controller adaptive runs the switching scenario (any arena with --arena), not "
                          f"{opt.scenario}")
    over = dict(opt.adaptive)
    if opt.duration is not None:
        if "max_duration" in over and float(over["max_duration"]) != float(opt.duration):
            raise LaunchError(f"--duration {opt.duration:g} s disagrees with the adaptive max_duration "
                              f"{over['max_duration']} s (give one)")
        over["max_duration"] = float(opt.duration)
    params = adaptive_params(over)
    k = opt.barcode_period / opt.dt
    if not (opt.barcode_period > 0 and abs(k - round(k)) < MATCH_TOL):
        raise LaunchError(f"the decisions are taken at barcode times: --barcode-period {opt.barcode_period:g} s must "
                          f"be a multiple of the time step {opt.dt:g} s")
    arena = opt.arena or "d3"
    agents = TABLE_II_AGENTS if opt.agents is None else int(opt.agents)
    if agents < 1:
        raise LaunchError(f"need at least one agent, got {agents}")
    notes = [f"adaptive controller {', '.join(f'{k}={v}' for k, v in over.items()) or '(defaults)'}"]
    if opt.arena is not None and opt.arena != "d3":
        notes.append(f"arena {opt.arena}")
    if agents != TABLE_II_AGENTS:
        notes.append(f"{agents} agents instead of the paper's {TABLE_II_AGENTS}")
    return RunScenario(opt.scenario, arena, agents, (), None, tuple(notes), "adaptive", params,
                    float(opt.barcode_period))
