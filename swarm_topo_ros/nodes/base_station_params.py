"""The base station's ROS parameters: declared read-only, validated, and gathered in :class:`BaseStationParams`.

Parameters (read-only after start; defaults from ``defaults.TOPOLOGY`` / ``ROS``):
    n_events (int), n_landmarks (int), nu (int 0/1/2), window (double, s; inf = every event),
    min_persistence_fraction (double), subsamples (int, >= 1), subsample_quorum (int; 0 = a majority of
    subsamples), confirm_boundary_growth, confirm_merged_components, components_from_agent_groups,
    join_met_pieces (bool), walk_metric_motions (str: comma-separated motions whose windows use the walk
    metric, default "RW"; "" = the paper's time metric everywhere), max_floor (double, s: the interior
    estimates' feature floor is at most this; 0 = the scale-free floor alone): the estimate's ``TopologyParams``.
    seed (int): seed of the witness subsample and the first landmark.
    barcode_period (double, s of sim time): period of the periodic barcodes.
    tag_qos_depth (int): depth of the tag subscription when ``tag_keep_all`` is false.
    tag_keep_all (bool, default true): KEEP_ALL tag history (see ``qos.tag_subscription_qos``).
    tag_lead (double, s): stamps further ahead of the newest status are refused (default
        ``ROS.tag_lead_periods`` x barcode_period).
    compute_in_thread (bool, default true): run the estimate in a worker thread.
    compute_in_process (bool, default true): with ``compute_in_thread``, that thread hands each estimate
        to worker processes (``protocol/estimate_pool.py``: the estimate holds the GIL, so in a thread
        it stops the node from taking tags); false: the thread computes it.
    estimate_workers (int, default ``ROS.estimate_workers`` = 1): those processes; 2 computes a
        barcode's window and its confirming window at once (no gain measured on 2 cores).
    seed_bag (str): a rosbag2 directory recorded so far; its tags, statuses and phases are
        preloaded (``bag/preload.py``), so a station restarted mid-run continues with the barcodes
        of an uninterrupted one ("" = none; the name is kept for compatibility: it preloads).
    tag_key_file (str): the run's tag key (``protocol/tag_auth.py``, a file only its owner can read):
        tags whose ``mac`` does not check are refused as "not authenticated" ("" = tags are not
        authenticated; the default).
    expect_controller (bool, default false): a controller publishes ``/controller/phase`` (the launcher sets
        it): no periodic barcode is published before its first phase message, so the first barcodes carry
        their phase however late that message arrives.
    tag_shards (int): the run's tag topics (``protocol/tag_shards.py``): one reader per shard, all
        into the same store, admission and accounting (default 1: ``/encounter_tags``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from rclpy.node import Node

from swarm_topo_ros.defaults import ROS, TOPOLOGY, TopologyParams
from swarm_topo_ros.nodes.params import read_only, tag_key
from swarm_topo_ros.protocol.tag_auth import TagAuth
from swarm_topo_ros.protocol.tag_shards import validate_shards
from swarm_topo_ros.topology.estimate_plan import walk_metric_motions_from
from swarm_topo_ros.topology.significance import quorum

__all__ = ["BaseStationParams", "declare_base_station_params"]


@dataclass(frozen=True)
class BaseStationParams:
    """The base station's parameter values (units as in the module docstring)."""

    topology: TopologyParams
    seed: int
    barcode_period: float
    tag_qos_depth: int
    tag_keep_all: bool
    tag_lead: float
    compute_in_thread: bool
    seed_bag: str
    compute_in_process: bool = True
    estimate_workers: int = ROS.estimate_workers
    tag_auth: TagAuth | None = None
    tag_shards: int = 1
    expect_controller: bool = False


def declare_base_station_params(node: Node) -> BaseStationParams:
    """Declare the base station's parameters on ``node``; return their values (``ValueError`` naming the
    bad ones)."""
    def p(name, default, description):
        return node.declare_parameter(name, default, read_only(description)).value

    window = float(p("window", math.inf if TOPOLOGY.window is None else float(TOPOLOGY.window),
                     "time window of the events used, s (inf = every event)"))
    topology = TopologyParams(
        n_events=int(p("n_events", TOPOLOGY.n_events, "events used as witnesses")),
        n_landmarks=int(p("n_landmarks", TOPOLOGY.n_landmarks, "maxmin landmarks")),
        nu=int(p("nu", TOPOLOGY.nu, "lazy witness parameter (0, 1, 2)")),
        window=None if math.isinf(window) else window,
        min_persistence_fraction=float(p("min_persistence_fraction", TOPOLOGY.min_persistence_fraction,
                                         "persistent bar: length >= this x filtration end")),
        subsamples=int(p("subsamples", TOPOLOGY.subsamples, "witness subsamples per window; their majority "
                                                            "(subsample_quorum) gives its Betti numbers")),
        subsample_quorum=int(p("subsample_quorum", TOPOLOGY.subsample_quorum or 0,
                               "votes a window's Betti numbers need (0 = a majority of subsamples)")) or None,
        confirm_boundary_growth=bool(p("confirm_boundary_growth", TOPOLOGY.confirm_boundary_growth,
                                       "under WF, a confident earlier window with part of the boundary confirms")),
        confirm_merged_components=bool(p("confirm_merged_components", TOPOLOGY.confirm_merged_components,
                                         "interior: an earlier window with the same loops and more "
                                         "components (sub-swarms since mixed) confirms")),
        components_from_agent_groups=bool(p("components_from_agent_groups", TOPOLOGY.components_from_agent_groups,
                                            "interior: one group of agents and a connected complex give one "
                                            "component; the H1 bars alone are judged")),
        join_met_pieces=bool(p("join_met_pieces", TOPOLOGY.join_met_pieces,
                               "interior: a complex in pieces whose agents met is one component per group; "
                               "the pieces' loops add up")),
        walk_metric_motions=walk_metric_motions_from(p(
            "walk_metric_motions", ",".join(TOPOLOGY.walk_metric_motions),
            "motions (comma-separated) whose windows weigh an agent's links by the random walk's rms "
            "displacement, not by time ('' = the paper's time metric everywhere)")),
        max_floor=float(p("max_floor", TOPOLOGY.max_floor or 0.0,
                          "interior estimates: the feature floor is at most this, s (0 = the scale-free "
                          "floor alone)")) or None)
    quorum(topology.subsamples, topology.subsample_quorum)  # ValueError naming the setting
    seed = int(p("seed", 0, "seed of the witness subsample and the first landmark"))
    period = float(p("barcode_period", ROS.barcode_period, "sim-time period of the barcodes, s"))
    depth = int(p("tag_qos_depth", ROS.tag_qos_depth, "history depth of the tag subscription"))
    keep_all = bool(p("tag_keep_all", True,
                      "KEEP_ALL tag history (lossless when behind); false = the contract's KEEP_LAST tag_qos_depth"))
    tag_lead = float(p("tag_lead", ROS.tag_lead_periods * period,
                       "refuse tags stamped more than this ahead of the newest /swarm/status, s of sim time "
                       "(default ROS.tag_lead_periods x barcode_period)"))
    in_thread = bool(p("compute_in_thread", True, "run the estimate in a worker thread"))
    in_process = bool(p("compute_in_process", True, "with compute_in_thread: that thread has each estimate "
                                                    "computed in a worker process (off this node's GIL)"))
    workers = int(p("estimate_workers", ROS.estimate_workers,
                    "worker processes of the estimates (with compute_in_process); 2: a window and its "
                    "confirming window at once"))
    seed_bag = str(p("seed_bag", "", "rosbag2 directory recorded so far: preload its tags, statuses and phases "
                                     "(restart mid-run)"))
    key_file = str(p("tag_key_file", "", "the run's tag key file (mode 0600): refuse tags whose mac does not "
                                         "check ('' = tags not authenticated)"))
    shards = validate_shards(p("tag_shards", 1, "tag topics, one reader each (1 = /encounter_tags; else "
                                                "/encounter_tags/shard_0 ...)"))
    expect_controller = bool(p("expect_controller", False,
                               "a controller publishes /controller/phase: no periodic barcode before its "
                               "first phase message"))
    t = topology
    if not (t.n_events is not None and t.n_events >= 1 and t.n_landmarks >= 1 and t.nu in (0, 1, 2)
            and window > 0 and period > 0 and 0 <= t.min_persistence_fraction <= 1 and depth >= 1
            and 0 <= tag_lead < math.inf and workers >= 1
            and (t.max_floor is None or 0 < t.max_floor < math.inf)):
        raise ValueError(f"bad base_station parameters: {t}, barcode_period={period}, "
                         f"tag_qos_depth={depth}, tag_lead={tag_lead} (finite, >= 0), "
                         f"estimate_workers={workers} (>= 1), max_floor (finite, >= 0 s)")
    return BaseStationParams(topology, seed, period, depth, keep_all, tag_lead, in_thread, seed_bag, in_process,
                             workers, tag_key(key_file), shards, expect_controller)
