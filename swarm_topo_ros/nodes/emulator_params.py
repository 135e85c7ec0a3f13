"""The emulator's ROS parameters: declared read-only, validated, and gathered in :class:`EmulatorParams`.

Parameters (all read-only after start):
    arena (str): d1, d2, d3 or a GeoJSON/WKT file in mm (default d2).
    agents (int): number of biobots (default 150).
    seed (int): seeds placement and motion (default 0).
    duration (double, s): stop after this much sim time and exit 0 (default inf: run until stopped).
    tau_exit (double, s): initial tau_exit of every agent (default 7.69, NM; inf = WF, 0 = RW).
    init (str): initial placement, cluster or uniform (default cluster).
    dt (double, s): time step (default MotionParams.dt = 0.1).
    realtime_factor (double): 0 = as fast as possible; X = X sim s per wall s (default 0).
    controller_hold (bool): wait for /controller/phase and never pass its t_end (default false);
        a ``finished`` phase with a finite t_end ends the run there (as ``duration`` does).
    max_lead (double, s): never more than this ahead of the newest barcode's window_end (default inf).
    recorder_hold (bool): the recorder is part of the holds (default false; the launcher sets it with
        ``--record``): never more than ``max_lead`` s of sim time ahead of the sim time through which
        the recorder's bag holds every tag, nor ``ROS.recorder_max_backlog`` tags ahead of it
        (``/recorder/status``), and at the end wait up to ``ROS.recorder_end_timeout`` wall s for
        the bag to hold the last tag.
    min_status_subscribers (int): wait until /swarm/status has this many matched subscriptions
        before the first step (default 0).
    min_tag_subscribers (int): wait until every biobot's tag publisher has this many matched
        subscriptions before the first step (default 0).
    match_settle (double, wall s): then wait this long more (default 1.0).  Measured: a writer
        sees the match before the reader does; a tag sent in between is lost for a volatile
        reader (one tag at t = 0.7 s of 250 writers -> base station process), and the lossless
        protocol then stalls for good.
    log_period (double, s of sim time): INFO progress log period (default 10).
    ground_truth_period (double, s of sim time): publish every agent's position on
        /ground_truth/poses (geometry_msgs/PoseArray, m; evaluation only, the base
        station never reads it) every this many s; 0 = never (default).
    publish_ground_truth (bool): also publish the viewer stream at those samples (default false):
        /ground_truth/markers (visualization_msgs/MarkerArray: walls, holes, agents coloured by
        motion state, encounters) and, once and latched, /ground_truth/arena (std_msgs/String,
        GeoJSON in mm); see :mod:`swarm_topo_ros.nodes.ground_truth_markers`.  With
        ``ground_truth_period`` 0 the samples (poses too) are taken every
        ``EXPLORED.sample_period`` s.  Evaluation only: nothing else of the run changes.
    timing_file (str): write the start-up and stepping times (``time.monotonic()`` s, see
        ``EmulatorNode.timing``) as JSON to this file after the first step and again at the
        end; "" = none (default).  The launcher puts them in ``summary.json``.
    tag_key_file (str): the run's tag key (``protocol/tag_auth.py``, a file only its owner can read):
        every tag carries its MAC ("" = tags are not authenticated, ``mac`` all zeros; the default).
    tag_shards (int): the tags travel on this many topics, biobot i on shard i mod K
        (``protocol/tag_shards.py``; default 1: ``/encounter_tags``); at most ``agents``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from rclpy.node import Node

from swarm_topo_ros.defaults import EXPLORED, INIT, MOTION, TAU_EXIT_NM
from swarm_topo_ros.nodes.params import read_only, tag_key
from swarm_topo_ros.protocol.tag_auth import TagAuth
from swarm_topo_ros.protocol.tag_shards import validate_shards

__all__ = ["EmulatorParams", "declare_emulator_params"]


@dataclass(frozen=True)
class EmulatorParams:
    """The emulator's parameter values (units as in the module docstring)."""

    arena: str
    agents: int
    seed: int
    duration: float
    tau_exit: float
    init: str
    dt: float
    realtime_factor: float
    controller_hold: bool
    max_lead: float
    recorder_hold: bool
    min_tag_subscribers: int
    min_status_subscribers: int
    match_settle: float
    log_period: float
    ground_truth_period: float
    publish_ground_truth: bool
    timing_file: str
    tag_auth: TagAuth | None = None
    tag_shards: int = 1


def declare_emulator_params(node: Node) -> EmulatorParams:
    """Declare the emulator's parameters on ``node``; return their values (``ValueError`` naming the
    bad ones).  ``publish_ground_truth`` with ``ground_truth_period`` 0 samples every
    ``EXPLORED.sample_period`` s."""
    def p(name, default, description):
        return node.declare_parameter(name, default, read_only(description)).value

    arena = p("arena", "d2", "d1, d2, d3 or a GeoJSON/WKT file (mm)")
    n = p("agents", 150, "number of biobots")
    seed = p("seed", 0, "random seed of placement and motion")
    duration = float(p("duration", math.inf, "sim time to run, s (inf = until stopped)"))
    tau0 = p("tau_exit", TAU_EXIT_NM, "initial tau_exit of every agent, s (inf = WF, 0 = RW)")
    init = p("init", INIT.mode, "initial placement: cluster or uniform")
    dt = float(p("dt", MOTION.dt, "time step, s"))
    rtf = float(p("realtime_factor", 0.0, "sim s per wall s; 0 = as fast as possible"))
    hold = bool(p("controller_hold", False, "wait for /controller/phase, never pass its t_end"))
    max_lead = float(p("max_lead", math.inf, "max sim s ahead of the newest barcode window_end"))
    recorder_hold = p("recorder_hold", False, "hold the swarm within max_lead s and ROS.recorder_max_backlog "
                                              "tags of the recorder's bag (/recorder/status)")
    if not isinstance(recorder_hold, bool):
        raise ValueError(f"bad emulator parameter: recorder_hold={recorder_hold!r} (true or false)")
    min_tag = int(p("min_tag_subscribers", 0, "matched tag subscriptions needed before stepping"))
    min_status = int(p("min_status_subscribers", 0,
                       "wait until /swarm/status has this many matched subscriptions before the first step"))
    settle = float(p("match_settle", 1.0,
                     "wall s to wait after min_tag_subscribers is met, so the subscribers match every writer too"))
    log_period = float(p("log_period", 10.0, "progress log period, s of sim time"))
    gt_period = float(p("ground_truth_period", 0.0, "publish every agent's position (evaluation only) every "
                                                    "this many s of sim time; 0 = never"))
    viewer = p("publish_ground_truth", False, "also publish /ground_truth/markers and the latched "
                                              "/ground_truth/arena (evaluation only)")
    if not (isinstance(viewer, bool) and 0 <= gt_period < math.inf):
        raise ValueError(f"bad emulator parameters: publish_ground_truth={viewer!r} (true or false), "
                         f"ground_truth_period={gt_period} (finite, >= 0 s; 0 = never)")
    if viewer and gt_period == 0:
        gt_period = EXPLORED.sample_period
    timing_file = str(p("timing_file", "", "write the start-up and stepping times as JSON to this file ('' = none)"))
    key = tag_key(str(p("tag_key_file", "", "the run's tag key file (mode 0600): sign every tag ('' = none)")))
    shards = validate_shards(p("tag_shards", 1, "tag topics: biobot i publishes on shard i mod tag_shards "
                                                "(1 = /encounter_tags)"), n)
    if not (n >= 1 and dt > 0 and rtf >= 0 and duration >= 0 and max_lead >= 0 and log_period > 0):
        raise ValueError(f"bad emulator parameters: agents={n} (>= 1), dt={dt} (> 0), realtime_factor="
                         f"{rtf} (>= 0), duration={duration} (>= 0), "
                         f"max_lead={max_lead} (>= 0), log_period={log_period} (> 0)")
    return EmulatorParams(str(arena), int(n), int(seed), duration, tau0, str(init), dt, rtf, hold, max_lead,
                          recorder_hold, min_tag, min_status, settle, log_period, gt_period, viewer, timing_file,
                          key, shards)
