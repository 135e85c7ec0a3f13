"""Defaults of the ROS 2 node graph: topics, periods, holds, QoS depths, the viewer."""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class RosParams:
    """Defaults of the ROS 2 node graph."""

    #: Topic of the encounter tags (every biobot publishes on it).
    tag_topic: str = "/encounter_tags"
    #: Topic of the barcodes (transient local: a late subscriber gets the last).
    barcode_topic: str = "/barcodes"
    #: Topic of the controller's current phase (transient local).
    phase_topic: str = "/controller/phase"
    #: Topic of the emulator's lossless-accounting heartbeat (swarm_topo_msgs/SwarmStatus).
    status_topic: str = "/swarm/status"
    #: Topic of the simulated clock (rosgraph_msgs/Clock; ROS's own name, nodes with use_sim_time read it).
    clock_topic: str = "/clock"
    #: Sim-time period of the base station's barcodes, s.
    barcode_period: float = 10.0
    #: The launcher's emulator runs at most this many barcode periods of sim time ahead of the newest
    #: barcode (``max_lead``; flow control: bounded queues; must be >= 1, see docs/ros_graph.md).
    #: Measured (bench/README.md, Table II through the launcher): 1, 1.5 and 2 periods all lossless;
    #: 1.5 stepped fastest (24.3x real time while stepping against 20.4x and 16.3x).
    max_lead_periods: float = 1.5
    #: Depth of the reliable tag QoS history.
    tag_qos_depth: int = 10000
    #: Topic of the recorder's progress (swarm_topo_msgs/RecorderStatus): through which sim time its bag
    #: holds every published tag; the emulator's ``recorder_hold`` and the launcher read it.
    recorder_status_topic: str = "/recorder/status"
    #: With ``recorder_hold``, the emulator never has more than this many tags published and not yet in the
    #: bag (besides never running more than ``max_lead`` s of sim time ahead of the bag).  Measured
    #: (docs/ros_graph.md, "Recording"): a recorder whose tag reader reached its cap of ``tag_qos_depth``
    #: unread samples (Fast DDS ``max_samples``, the package profile) while it lagged took no message
    #: of any topic for the rest of the run; half the cap keeps it clear of that.
    recorder_max_backlog: int = 5000
    #: Wall s between two ``/recorder/status`` messages while the bag grows (one more when it closes).
    recorder_status_period: float = 0.05
    #: Wall s the emulator waits, once its run is over, for the recorder to confirm the last tags
    #: (then it logs what the bag lacks and exits; the launcher reports the short bag).
    recorder_end_timeout: float = 60.0
    #: How far a tag's stamp may be ahead of the newest /swarm/status stamp
    #: before the base station refuses it ("stamp ahead of the sim clock"), in
    #: barcode periods (the base station's ``tag_lead`` default, s, is this x
    #: its ``barcode_period``: 20 s at the default 10 s).
    #: Measured (250 agents, d3, emulator in another process, no holds): real
    #: tags arrive 0.1 s (one step) ahead of the newest status on an idle
    #: machine, up to 2.4-5.9 s with the 2 cores loaded (the status reader
    #: lags the tag reader).  A refused real tag stalls the lossless protocol
    #: for good, so the bound is what a launched run can reach: the emulator
    #: never runs more than its max_lead (1.5 barcode periods = 15 s) past the
    #: newest barcode, whose window ends at or before the newest status the
    #: base station holds.  2 periods cover that; a forged stamp inside it gains
    #: nothing (it still needs its partner and is refused when its window is
    #: confirmed), and 1e9 s stamps are refused at once.
    tag_lead_periods: float = 2.0
    #: Tags the base station keeps, unjudged, before its first /swarm/status
    #: (more are refused, "no swarm status yet").  The emulator publishes its
    #: first status before its first step and waits for the base station to
    #: match it; real tags come before it only by reordering between writers.
    #: 100,000 tags (a few MB) bound what a flood sent before the run can take.
    tags_before_status_max: int = 100_000
    #: Largest swarm ``swarm-topo run`` launches through the node graph unless
    #: told otherwise (``--max-biobots``): the largest size that completed lossless on 2 cores, with one tag
    #: shard per ``max_writers_per_tag_reader`` biobots (session 11: 1000 biobots on 4 shards, 676,756 of
    #: 676,756 tags, at 0.29 x real time; 500 on 2 shards at 3.2 x; session 13, the shard writers without
    #: piggyback heartbeats: 0.49 x and 4.2-5.9 x; session 18, with ``shm_segment_bytes`` /
    #: ``shm_port_queue_capacity``: 1.7-2.0 x and 10.1 x; before the shards 500 stalled or crawled and 1000
    #: stalled: docs/ros_graph.md, "Swarm size").  Larger swarms were not tried; they run offline
    #: (``swarm-topo simulate`` / ``estimate`` / ``study``: the same core).
    max_graph_biobots: int = 1000
    #: Writers one tag reader is given at most when the launcher chooses the number of tag shards
    #: (``protocol/tag_shards.py``; ``swarm-topo run --tag-shards``): the largest swarm one reader carried
    #: lossless in every run here (``max_graph_biobots``), so up to 250 biobots keep the single topic.
    max_writers_per_tag_reader: int = 250
    #: Whether the tag writers of a sharded run (the biobots' publishers on the shard topics, and only
    #: those: the package's Fast DDS profile names them, ``fastdds_profile.py``) send a heartbeat with every
    #: tag.  Off: a reader walks its history and its writer list once per heartbeat (session 12's perf
    #: profile: 70 % of a tag reader's time at 500 writers), and the writers' periodic heartbeat (3 s) still
    #: repairs a lost tag.  Session 13, back to back, lossless: 500 biobots 5.89 / 5.12, 4.38 / 4.95,
    #: 4.19 / 3.17 x without / with (the emulator's CPU 20-32 % lower in each pair), 1000 0.49 / 0.40 x
    #: (base station 436 / 616 CPU s); the single topic (up to 250) keeps them (no difference outside the
    #: noise).  docs/ros_graph.md, "Where a tag reader's time goes".
    tag_heartbeat_piggyback: bool = False
    #: Shared-memory transport of the processes ``swarm-topo run`` launches (their Fast DDS profile,
    #: ``fastdds_profile.py``) for a run of ``shm_reference_biobots`` biobots: segment size, bytes, and port
    #: queue capacity, descriptors; a run of n biobots gets them times (n / 1000)^2, the growth of the
    #: clustered start's burst (``fastdds_profile.shm_sizes``: 263,264 tags in the first 15 s at 1000 on
    #: D3 x 4, 15,700 at 250 on D3, the same density).  With
    #: Fast DDS's defaults (512 KiB, 512) the burst of a clustered start at 1000 biobots (263,264 tags in
    #: the first 15 s of sim time, ``max_lead``, sent within seconds) overflows the base station's port
    #: queue; the dropped tags are repaired only at the writers' heartbeats while the reader's history
    #: holds every later tag of those writers, and each heartbeat walks it: 2 of 2 runs stalled at sim
    #: t = 15 s with tags of the first 0.1 s missing for minutes (session 18).  32 MiB / 16,384: lossless
    #: at 1.7 and 1.0 x real time, the second after a 70 s repair at the start.  128 MiB / 524,288 (twice
    #: that burst): lossless without a missing tag at 2.0 x (docs/ros_graph.md, "Shared memory").
    #: At 250 biobots (8 MiB, 32,768; session 25, docs/ros_graph.md "Shared memory at 250") with Fast
    #: DDS's default transport the first barcode waited 3.3-7.0 s (the barcode latency max; not profiled,
    #: the same burst), with the sized one 0.48-0.82 s, and the run stepped 36-40 x instead of 25-30 x.
    shm_segment_bytes: int = 128 * 1024 * 1024
    shm_port_queue_capacity: int = 524288
    #: The swarm size ``shm_segment_bytes`` and ``shm_port_queue_capacity`` were measured for.
    shm_reference_biobots: int = 1000
    #: Worker processes of the base station's estimates (``estimate_workers``, ``protocol/estimate_pool.py``).
    #: With 2, a barcode's window and its confirming window are computed at once; on 2 cores that did not
    #: lower the barcode latency (bench/README.md), so 1; more cores may use 2.
    estimate_workers: int = 1
    #: Evaluation-only ground truth: every agent's position (geometry_msgs/PoseArray,
    #: metres, frame ``ground_truth_frame``), published by the emulator every
    #: ``ground_truth_period`` s of sim time when asked.  The base station never
    #: subscribes; the launcher's run monitor judges each phase against it.
    ground_truth_topic: str = "/ground_truth/poses"
    ground_truth_frame: str = "arena"
    #: Transient-local depth of the ground-truth topic: samples a late reader still gets.
    ground_truth_depth: int = 1200
    #: Evaluation-only viewer stream (visualization_msgs/MarkerArray, sim time,
    #: frame ``ground_truth_frame``): walls and holes, agents, encounter events.
    ground_truth_markers_topic: str = "/ground_truth/markers"
    #: Evaluation-only, latched: the arena's geometry as GeoJSON (std_msgs/String, mm).
    ground_truth_arena_topic: str = "/ground_truth/arena"

    # -- waits and depths of the nodes (wall s unless said; each is a node parameter or a QoS profile)
    #: The controller waits this long for every biobot's parameter service at start-up.
    controller_startup_timeout: float = 60.0
    #: A switch of tau_exit fails for a biobot that has not answered within this long.
    switch_timeout: float = 10.0
    #: A parameter request without an answer is re-sent after this long.
    request_timeout: float = 1.0
    #: The emulator re-publishes its status this often while held, so late joiners learn the sim time.
    status_heartbeat_period: float = 1.0
    #: At the end, the emulator waits this long for every tag and status to be acknowledged.
    emulator_flush_timeout: float = 2.0
    #: The base station's watchdog (steady clock) looks for a stalled lossless condition this often.
    watchdog_period: float = 5.0
    #: The base station keeps this many published barcodes (tests and the monitor read them).
    barcodes_kept: int = 100
    #: The launcher's run monitor keeps the arrival times of this many newest statuses for the barcode
    #: latencies (410 s of sim time at dt 0.1 s; a barcode never lags its window end by more than
    #: ``max_lead`` in a launched run).
    monitor_statuses_kept: int = 4096
    #: QoS depths: ``/swarm/status`` (transient local: a late reader gets the last ones), ``/clock``,
    #: ``/barcodes`` (transient local: a late subscriber gets the last 50), ``/controller/phase`` (transient
    #: local, the run's whole phase history: at depth 1 a new phase's message could replace the last one of
    #: the phase before it in the writer's history before a slow reader had it, and the base station then
    #: never computed that phase's phase-end barcode; seen in 2 of 7 full test runs).
    status_qos_depth: int = 100
    clock_qos_depth: int = 10
    barcode_qos_depth: int = 50
    phase_qos_depth: int = 100


ROS = RosParams()


@dataclass(frozen=True)
class ViewerParams:
    """How the emulator's opt-in viewer stream draws the world (``publish_ground_truth``;
    nodes/ground_truth_markers.py).  Sizes in mm (sent in m), times in s, colours RGBA
    in [0, 1].  Evaluation only: none of it reaches the mapper."""

    #: Line width of the walls (outer boundary of each region) and holes, mm.
    wall_width: float = 4.0
    #: Diameter of an agent's point, mm (about one body length, ~12 mm, made visible).
    agent_size: float = 15.0
    #: Diameter of an encounter's sphere, mm: the encounter threshold T_e.
    encounter_size: float = 25.0
    #: Lifetime of an encounter's marker, s.  A viewer counts it on its own clock
    #: from receipt: RViz with use_sim_time in sim time, Foxglove playing a bag
    #: in the bag's log time (wall receive time).
    encounter_lifetime: float = 3.0
    wall_color: tuple[float, float, float, float] = (0.15, 0.15, 0.15, 1.0)
    hole_color: tuple[float, float, float, float] = (0.55, 0.25, 0.1, 1.0)
    #: Agent colours by motion state: random walk (central zone, moving),
    #: wall following (peripheral zone, moving), stopped (either zone).
    walk_color: tuple[float, float, float, float] = (0.12, 0.47, 0.71, 1.0)
    wall_follow_color: tuple[float, float, float, float] = (1.0, 0.5, 0.05, 1.0)
    stopped_color: tuple[float, float, float, float] = (0.5, 0.5, 0.5, 1.0)
    encounter_color: tuple[float, float, float, float] = (0.84, 0.15, 0.16, 0.6)


VIEWER = ViewerParams()


def biobot_name(index: int) -> str:
    """Node name of biobot ``index`` (``biobot_000`` ...)."""
    return f"biobot_{index:03d}"
