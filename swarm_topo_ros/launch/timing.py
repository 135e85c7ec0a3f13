"""Start-up stages, stepping wall time and barcode latency of a launched run (``summary.json`` fields).

The emulator and the controller write their own stage times (``timing_file``
parameter: JSON of ``time.monotonic()`` s, i.e. CLOCK_MONOTONIC, one clock
for every process of the machine) and the launcher reads them after the run;
the barcode latency comes from the run monitor's arrival times
(``nodes/run_monitor.py``).  Pure functions; None where a stage never
happened (a run stopped early) or a file is missing.
"""
from __future__ import annotations

import json
import statistics
from pathlib import Path

#: What ``barcode_latency_s`` measures (also written into summary.json).
BARCODE_LATENCY_DEFINITION = (
    "per barcode: wall time from the run monitor's receipt of the first /swarm/status with stamp >= the "
    "barcode's window_end (published by the emulator right after the tags of that step) to the monitor's "
    "receipt of the barcode")


def read_timing(path: Path) -> dict | None:
    """The JSON a node wrote to its ``timing_file`` (None if missing or unreadable)."""
    try:
        return json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return None


def clock_dropped(controller: dict | None) -> int:
    """Sim-time stamps the controller dropped (its timing file's ``clock_dropped``: topic -> reason -> count)."""
    per_topic = (controller or {}).get("clock_dropped") or {}
    return sum(int(n) for reasons in per_topic.values() for n in reasons.values())


def _diff(a, b) -> float | None:
    return None if a is None or b is None else round(float(a) - float(b), 4)


def startup_summary(wall0: float | None, emulator: dict | None, controller: dict | None) -> dict:
    """``startup_s``: wall s of each start-up stage (``wall0`` = the launcher's ``time.monotonic()`` at start).

    - ``processes_s``: launcher start -> the emulator's constructor (process spawn, Python and rclpy
      imports);
    - ``node_creation_s``: creating the N biobot nodes (the emulator's ``biobot_creation_s``);
    - ``discovery_s``: biobots created -> first step started: the controller's clients all ready
      (unless the controller knows the biobots' ``created_tau_exit``, as in a launched run: then they
      are waited for before the first switch that changes it, and ``controller_ready_s`` can be later
      than the first step), phase 0 switched and received, the tag and status subscribers matched and ``match_settle``;
      of which ``controller_ready_s`` (every biobot's ``set_parameters`` service ready at the
      controller), ``phase0_received_s`` (phase 0 at the emulator), ``subscribers_matched_s``
      (the emulator's tag and status subscribers matched, before ``match_settle``), all from the
      biobots' creation (``controller_ready_s`` is the controller's clock reading against the
      emulator's: it can be a few ms below 0 when the last service is seen before the emulator
      notes the end of the creation);
    - ``first_step_s``: the first step (world step, tags, clock, status);
    - ``total_s``: launcher start -> end of the first step.
    """
    e = emulator or {}
    c = controller or {}
    return {
        "processes_s": _diff(e.get("init"), wall0),
        "node_creation_s": None if e.get("biobot_creation_s") is None else round(float(e["biobot_creation_s"]), 4),
        "discovery_s": _diff(e.get("first_step_start"), e.get("created")),
        "first_step_s": _diff(e.get("first_step_end"), e.get("first_step_start")),
        "total_s": _diff(e.get("first_step_end"), wall0),
        "controller_ready_s": _diff(c.get("services_ready"), e.get("created")),
        "phase0_received_s": _diff(e.get("first_phase"), e.get("created")),
        "subscribers_matched_s": _diff(e.get("matched"), e.get("created")),
    }


def step_wall(emulator: dict | None) -> float | None:
    """``step_wall_s``: the emulator's first step start -> its last step end, wall s (holds included)."""
    e = emulator or {}
    return _diff(e.get("last_step_end"), e.get("first_step_start"))


def barcode_latency_summary(latencies) -> dict:
    """``barcode_latency_s`` from the monitor's (window_end, phase_end, latency s) triples."""
    lat = [float(x) for _, _, x in latencies]
    per = [float(x) for _, pe, x in latencies if not pe]
    end = [float(x) for _, pe, x in latencies if pe]

    def stats(v):
        return (None, None) if not v else (round(statistics.median(v), 4), round(max(v), 4))

    med, mx = stats(lat)
    worst = max(latencies, key=lambda t: float(t[2]), default=None)
    return {"median": med, "max": mx, "n": len(lat),
            # the barcode of the max: its window_end (sim s) and whether it was a phase end
            "max_at": None if worst is None else {"window_end_s": float(worst[0]), "phase_end": bool(worst[1])},
            "periodic": dict(zip(("median", "max"), stats(per))),
            "phase_end": dict(zip(("median", "max"), stats(end))),
            "definition": BARCODE_LATENCY_DEFINITION}


def format_timing(summary: dict) -> str:
    """One line: start-up stages, stepping wall time, barcode latency (for the launcher's last lines)."""
    st = summary.get("startup_s") or {}

    def f(v):
        return "-" if v is None else f"{v:.2f}"

    parts = [f"start-up {f(st.get('total_s'))} s (processes {f(st.get('processes_s'))}, biobot nodes "
             f"{f(st.get('node_creation_s'))}, discovery {f(st.get('discovery_s'))} [controller ready "
             f"{f(st.get('controller_ready_s'))}], first step {f(st.get('first_step_s'))})",
             f"stepping {f(summary.get('step_wall_s'))} s"]
    bl = summary.get("barcode_latency_s") or {}
    if bl.get("n"):
        at = bl.get("max_at") or {}
        where = "" if not at else f" at t = {at['window_end_s']:g} s{', a phase end' if at.get('phase_end') else ''}"
        parts.append(f"barcode latency median {f(bl.get('median'))} s, max {f(bl.get('max'))} s{where} "
                     f"({bl['n']} barcodes)")
    return "; ".join(parts)
