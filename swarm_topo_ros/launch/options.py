"""What to launch: :class:`LaunchOptions` (what ``swarm-topo run`` passes to ``runner.launch``).  No rclpy."""
from __future__ import annotations

from dataclasses import asdict, dataclass, field
from pathlib import Path

from swarm_topo_ros.defaults import MOTION, ROS


@dataclass
class LaunchOptions:
    """What to run.  Times in s of sim time unless said wall."""

    out: Path
    scenario: str = "switching"
    arena: str | None = None  # None = the scenario's
    agents: int | None = None  # None = the scenario's
    max_biobots: int = ROS.max_graph_biobots  # larger swarms are refused up front (the reason: defaults/ros.py)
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
    tag_auth: bool = False  # a per-run key in OUT/tag.key; every tag carries its MAC (protocol/tag_auth.py)
    tag_shards: int | None = None  # tag topics, one reader each (protocol/tag_shards.py); None = 1 per 250 biobots
    ground_truth: bool = False  # viewer stream (/ground_truth/markers, /ground_truth/arena), recorded with record
    startup_timeout: float = 120.0  # wall s for the controller to find the biobots
    run_timeout: float | None = None  # wall s for the whole run; None = 120 + 2 x duration
    end_grace: float = 60.0  # wall s after the emulator ended to get the last barcodes
    stop_timeouts: tuple[float, float] = (10.0, 5.0)  # wall s after SIGINT, after SIGTERM
    progress_period: float = 1.0  # wall s between progress lines (0 = none)
    figures: bool = True
    extra: dict = field(default_factory=dict)  # {"emulator": {...}, "base_station": {...}, "controller": {...}}


def options_dict(opt: LaunchOptions) -> dict:
    return {k: (str(v) if isinstance(v, Path) else v) for k, v in asdict(opt).items()}
