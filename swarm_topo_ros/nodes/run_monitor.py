"""The launcher's run monitor: progress of a run and the phase-end barcodes it collects.

``RunMonitorNode`` ("run_monitor") lives in the launcher's process and only
listens: ``/swarm/status`` (sim time, tags published), ``/ground_truth/poses``
(evaluation only: positions, for the explored-region truth), ``/barcodes``
(transient local, so none published before it joined is missed while the 50
deep history lasts), ``/controller/phase`` (transient local, depth 100) and, in a
recorded run, ``/recorder/status`` (what the bag holds).  It
keeps the latest status, every phase message, the latest periodic barcode and
the ``phase_end`` barcode of each phase (by phase name), and renders a one-line
progress report and the run's per-phase table.  No science here: Betti
numbers are the base station's.

Barcode latency (:meth:`RunMonitorNode.barcode_latencies`,
``protocol/barcode_latency.py``): per barcode, the wall time from the arrival
here of the first ``SwarmStatus`` whose stamp is >= the barcode's
``window_end`` to the arrival here of the barcode.  Both are taken by this
node's executor, so its own queueing delay counts on both sides.

Bounded memory over a run of any length: the latencies keep the last
``ROS.monitor_statuses_kept`` status arrivals; with ``frames_file`` the
ground-truth frames go to that file, not to memory (``sim/frames_log.py``).
"""
from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
from geometry_msgs.msg import PoseArray
from rclpy.context import Context
from rclpy.node import Node

from swarm_topo_msgs.msg import Barcode, ControllerPhase, RecorderStatus, SwarmStatus
from swarm_topo_ros.control.phase_record import splits_free_space
from swarm_topo_ros.defaults import ROS
from swarm_topo_ros.nodes.convert import barcode_pieces, barcode_rejections, barcode_to_dict, time_to_seconds
from swarm_topo_ros.nodes.ground_truth import cdr_to_positions
from swarm_topo_ros.nodes.qos import barcode_qos, ground_truth_qos, phase_qos, recorder_status_qos, status_qos
from swarm_topo_ros.protocol.barcode_latency import BarcodeLatency
from swarm_topo_ros.protocol.hold_gate import bag_holds
from swarm_topo_ros.sim.frames_log import FramesLog
from swarm_topo_ros.timebase import MATCH_TOL


class RunMonitorNode(Node):
    """Collects what a run reports (see the module docstring).

    Attributes:
        sim_time: stamp of the latest status, s (None before one).
        tags_published: cumulative tags of the latest status.
        n_agents: swarm size of the latest status.
        hold_until: the emulator's hold of the latest status, s.
        phases: phase index -> latest ControllerPhase of that index (not the finished one).
        finished: the final ControllerPhase (finished = true) once received.
        phase_end: phase name -> its phase_end Barcode.
        last_barcode: the newest Barcode (any kind); n_barcodes: how many were received.
        periodic: phase name -> [periodic barcodes, those that split the free space] (the map's
            passage evidence, ``PhaseRecord.n_periodic`` / ``n_split``).
        tags_received: the base station's cumulative tag count of the newest barcode.
        tags_admitted, tags_excess, tags_rejected (reason -> tags): the base station's
            admission counts, the largest any barcode carried (they only grow).
        latency: the barcode latencies (:class:`~swarm_topo_ros.protocol.barcode_latency.BarcodeLatency`).
        recorder: the newest ``RecorderStatus`` (None before one, or in a run without the recorder).
        poses_malformed: ``/ground_truth/poses`` messages that were not a PoseArray's CDR (dropped).
    """

    def __init__(self, *, context: Context | None = None, frames_file: str | Path | None = None) -> None:
        super().__init__("run_monitor", context=context, enable_rosout=False, start_parameter_services=False)
        self.sim_time: float | None = None
        self.tags_published = 0
        self.n_agents = 0
        self.hold_until = math.inf
        self.phases: dict[int, ControllerPhase] = {}
        self.finished: ControllerPhase | None = None
        self.phase_end: dict[str, Barcode] = {}
        self.last_barcode: Barcode | None = None
        self.n_barcodes = 0
        self.periodic: dict[str, list[int]] = {}
        self.tags_received = 0
        self.tags_admitted = 0
        self.tags_excess = 0
        self.tags_rejected: dict[str, int] = {}
        self.latency = BarcodeLatency(ROS.monitor_statuses_kept)
        self.recorder: RecorderStatus | None = None
        self.create_subscription(SwarmStatus, ROS.status_topic, self._on_status, status_qos())
        self.create_subscription(Barcode, ROS.barcode_topic, self._on_barcode, barcode_qos())
        # a deeper reader history than the contract's depth 1: an adaptive controller publishes
        # a phase's start and its extensions in quick succession, and every index must be seen
        self.create_subscription(ControllerPhase, ROS.phase_topic, self._on_phase, phase_qos())
        self._truth = FramesLog(frames_file)  # sim time s -> (N, 2) positions mm (ground truth)
        # raw: the poses are decoded with numpy (protocol/pose_array_cdr.py), not as 250 Pose objects
        self.poses_malformed = 0
        self.create_subscription(PoseArray, ROS.ground_truth_topic, self._on_poses, ground_truth_qos(), raw=True)
        self.create_subscription(RecorderStatus, ROS.recorder_status_topic, self._on_recorder, recorder_status_qos())

    def _on_recorder(self, msg: RecorderStatus) -> None:
        if self.recorder is None or msg.tags_recorded >= self.recorder.tags_recorded:
            self.recorder = msg

    def recorder_caught_up(self) -> bool:
        """True when the recorder's bag holds every tag of the newest status seen here and every barcode
        received here (the recorder's reader of /barcodes can match the base station's writer after the
        monitor's does: a short run once ended with 0 of its 3 barcodes in the bag)."""
        r = self.recorder
        if r is None or self.sim_time is None or int(r.barcodes_recorded) < self.n_barcodes:
            return False
        return bag_holds(time_to_seconds(r.stamp), int(r.tags_recorded), self.sim_time, self.tags_published, MATCH_TOL)

    def recorder_line(self) -> str:
        """What the recorder holds, for a progress or problem line ("-" before its first status)."""
        r = self.recorder
        if r is None:
            return "recorder: no /recorder/status"
        return (f"recorder: {r.tags_recorded} of {self.tags_published} tags, every tag through "
                f"{time_to_seconds(r.stamp):g} s; {r.barcodes_recorded} of {self.n_barcodes} barcodes")

    def _on_poses(self, data: bytes) -> None:
        try:
            t, xy = cdr_to_positions(data)
        except ValueError:  # not a PoseArray of this layout: counted, dropped
            self.poses_malformed += 1
            return
        self._truth.add(t, xy)

    def ground_truth(self) -> tuple[np.ndarray, np.ndarray]:
        """(T,) sim times s and (T, N, 2) positions mm of the ground-truth samples received, in time order."""
        return self._truth.frames(self.n_agents)

    def _on_status(self, msg: SwarmStatus) -> None:
        t = time_to_seconds(msg.stamp)
        self.latency.status(t, time.monotonic())
        if self.sim_time is None or t >= self.sim_time:
            self.sim_time = t
            self.tags_published = int(msg.tags_published)
            self.n_agents = int(msg.n_agents)
            self.hold_until = float(msg.hold_until)

    def _on_barcode(self, msg: Barcode) -> None:
        self.latency.barcode(float(msg.window_end), bool(msg.phase_end), time.monotonic())
        self.n_barcodes += 1
        if self.last_barcode is None or msg.window_end >= self.last_barcode.window_end:
            self.last_barcode = msg
        self.tags_received = max(self.tags_received, int(msg.tags_received))
        self.tags_admitted = max(self.tags_admitted, int(msg.tags_admitted))
        self.tags_excess = max(self.tags_excess, int(msg.tags_excess))
        for reason, n in barcode_rejections(msg).items():
            self.tags_rejected[reason] = max(self.tags_rejected.get(reason, 0), n)
        if msg.phase_end:
            self.phase_end[msg.phase] = msg
        elif msg.phase:
            tally = self.periodic.setdefault(msg.phase, [0, 0])
            tally[0] += 1
            tally[1] += splits_free_space(msg.betti, barcode_pieces(msg))

    def _on_phase(self, msg: ControllerPhase) -> None:
        if msg.finished:
            self.finished = msg
        else:
            self.phases[int(msg.index)] = msg

    def barcode_latencies(self) -> list[tuple[float, bool, float]]:
        """(window_end s, phase_end, latency wall s) of every barcode whose window end a status reached.

        Latency = the barcode's arrival minus the arrival of the first status with stamp >=
        ``window_end`` (see the module docstring); statuses are in stamp order (one writer).
        """
        return list(self.latency.latencies)

    # --------------------------------------------------------------- views
    @property
    def current_phase(self) -> ControllerPhase | None:
        return self.phases[max(self.phases)] if self.phases else None

    def complete(self, phase_names=None) -> bool:
        """True once the controller finished and every phase in ``phase_names`` has its phase-end barcode.

        ``phase_names`` None (an adaptive run: phases not known in advance):
        one phase-end barcode per phase index 0 .. the finished one (phase
        names are distinct).  Counted on the barcodes, not on the phase
        messages: the controller's writer keeps depth 1, so a reader can miss
        a short phase's ControllerPhase under load (seen once in a full test
        run), never its phase-end barcode.
        """
        if self.finished is None:
            return False
        if phase_names is None:
            return len(self.phase_end) >= int(self.finished.index) + 1
        return all(n in self.phase_end for n in phase_names)

    def progress_line(self) -> str:
        if self.sim_time is None:
            names = self.get_node_names()
            n_bots = sum(1 for n in names if n.startswith("biobot_"))
            others = sorted(n for n in names if not n.startswith("biobot_") and n != self.get_name())
            return (f"starting: {n_bots} biobot nodes discovered, other nodes: {', '.join(others) or '-'} "
                    "(no /swarm/status yet)")
        t = f"{self.sim_time:7.1f} s"
        ph = self.current_phase
        phase = "-" if ph is None else f"{ph.name} {ph.motion} (switched {ph.n_switched}, failed {ph.n_failed})"
        if self.finished is not None:
            phase = "finished"
        bc = self.last_barcode
        last = "-" if bc is None else (f"betti {list(bc.betti)} @ {bc.window_end:g} s"
                                       + (f" [{bc.phase} end]" if bc.phase_end else ""))
        return (f"sim t {t} | tags published {self.tags_published}, received {self.tags_received} | "
                f"phase {phase} | barcodes {self.n_barcodes}, last {last}")

    def phase_record(self, name: str) -> dict | None:
        """The phase-end barcode of phase ``name`` as JSON-native data (None if not received)."""
        msg = self.phase_end.get(name)
        return None if msg is None else barcode_to_dict(msg)
