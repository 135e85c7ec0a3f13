"""``use_sim_time`` is fixed after start-up like every other parameter; Ctrl-C ends the nodes with clean logs.

Before: ``ros2 param set /base_station use_sim_time false`` (or on the emulator,
the controller) was accepted mid-run; on SIGINT the base station logged
``Failed to publish: publisher's context is invalid`` (its worker thread
published a barcode after rclpy's signal handler had shut the context down)
and the emulator ``[FATAL] Exception in 'timers' callback``.
"""
from __future__ import annotations

import signal
import subprocess
import sys
import time

import pytest

pytest.importorskip("rclpy")
pytest.importorskip("swarm_topo_msgs.msg")

from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from ros_support import next_domain_id, ros_env, spin_until

from swarm_topo_ros.nodes.adaptive_controller import AdaptiveControllerNode
from swarm_topo_ros.nodes.base_station import BaseStationNode
from swarm_topo_ros.nodes.controller import ControllerNode
from swarm_topo_ros.nodes.emulator import EmulatorNode


def _make(kind: str, ctx):
    if kind == "emulator":
        return EmulatorNode(context=ctx, parameter_overrides=[Parameter("agents", value=2),
                                                              Parameter("arena", value="d1")])
    if kind == "base_station":
        return BaseStationNode(context=ctx)
    cls = ControllerNode if kind == "controller" else AdaptiveControllerNode
    return cls(context=ctx, parameter_overrides=[Parameter("agents", value=2)])


@pytest.mark.parametrize("kind", ["emulator", "base_station", "controller", "adaptive_controller"])
def test_use_sim_time_refuses_changes_after_startup(kind, ros_context):
    node = _make(kind, ros_context)
    try:
        before = node.get_parameter("use_sim_time").value
        assert before is (kind != "emulator")  # the emulator is the clock: wall time
        res = node.set_parameters([Parameter("use_sim_time", Parameter.Type.BOOL, not before)])[0]
        assert not res.successful and "use_sim_time is fixed at start-up" in res.reason
        assert node.get_parameter("use_sim_time").value is before
        assert node.get_clock().ros_time_is_active is before  # rclpy's time source never saw the change
        # setting the value it has changes nothing and is accepted
        assert node.set_parameters([Parameter("use_sim_time", Parameter.Type.BOOL, before)])[0].successful
        # the other parameters stay read-only
        other = "seed" if kind in ("emulator", "base_station") else "agents"
        assert not node.set_parameters([Parameter(other, Parameter.Type.INTEGER, 5)])[0].successful
    finally:
        node.destroy_node()


def test_use_sim_time_change_over_the_parameter_service_is_refused(ros_context, executor):
    """As ``ros2 param set /base_station use_sim_time false`` would do it."""
    import rclpy

    bs = BaseStationNode(context=ros_context)
    cli_node = rclpy.create_node("param_setter", context=ros_context)
    executor.add_node(bs)
    executor.add_node(cli_node)
    try:
        client = AsyncParameterClient(cli_node, "base_station")
        assert spin_until(executor, client.services_are_ready, timeout=10.0)
        fut = client.set_parameters([Parameter("use_sim_time", Parameter.Type.BOOL, False)])
        assert spin_until(executor, fut.done, timeout=10.0)
        (result,) = fut.result().results
        assert not result.successful and "use_sim_time" in result.reason
        assert bs.get_parameter("use_sim_time").value is True
    finally:
        cli_node.destroy_node()
        bs.destroy_node()


# ----------------------------------------------------------------- Ctrl-C
BAD_LOG = ("Traceback", "FATAL", "Failed to publish")


def test_a_barcode_finished_after_shutdown_is_dropped_quietly(tmp_path):
    """The worker thread's publish after the context is gone: no error, nothing counted as published."""
    import rclpy
    from ros_support import make_context

    from swarm_topo_ros.protocol.barcode_schedule import BarcodeJob

    ctx = make_context(tmp_path / "ros_log")
    bs = BaseStationNode(context=ctx, parameter_overrides=[Parameter("compute_in_thread", value=False)])
    try:
        job = BarcodeJob(10.0, 0.0, "", "", False)
        bs.compute_now(job)
        assert len(bs.barcodes) == 1  # published while the context is up
        rclpy.try_shutdown(context=ctx)
        bs.compute_now(job)  # raised RCLError before
        assert len(bs.barcodes) == 1
    finally:
        bs.destroy_node()
        rclpy.try_shutdown(context=ctx)


def test_sigint_mid_run_gives_clean_logs(tmp_path):
    """Emulator, base station and controller as processes; SIGINT while barcodes are being computed."""
    env = ros_env(tmp_path, next_domain_id(), SWARM_TOPO_NO_READER_PROFILE="1")
    agents = 60
    nodes = {
        "emulator": ["swarm_topo_ros.nodes.emulator", "-p", f"agents:={agents}", "-p", "arena:=d1",
                     "-p", "min_tag_subscribers:=1", "-p", "max_lead:=15.0", "-p", "log_period:=1000.0"],
        "base_station": ["swarm_topo_ros.nodes.base_station"],  # default n_events: its worker is busy
        "controller": ["swarm_topo_ros.nodes.controller", "-p", f"agents:={agents}"],
    }
    procs, logs = {}, {}
    try:
        for name, (module, *params) in nodes.items():
            logs[name] = tmp_path / f"{name}.err"
            with open(logs[name], "wb") as err:
                procs[name] = subprocess.Popen([sys.executable, "-m", module, "--ros-args", *params], env=env,
                                               stdout=subprocess.DEVNULL, stderr=err)
        # wait until the base station is busy with barcodes (its worker publishes while the signal comes)
        deadline = time.monotonic() + 60.0
        while logs["base_station"].read_text(errors="replace").count("barcode (periodic)") < 5:
            assert time.monotonic() < deadline, logs["base_station"].read_text()[-3000:]
            assert all(p.poll() is None for p in procs.values()), {n: logs[n].read_text()[-2000:] for n in logs}
            time.sleep(0.1)
        for p in procs.values():
            p.send_signal(signal.SIGINT)
        codes = {name: p.wait(timeout=20.0) for name, p in procs.items()}
    finally:
        for p in procs.values():
            if p.poll() is None:
                p.kill()
                p.wait()
    for name, path in logs.items():
        text = path.read_text(errors="replace")
        assert codes[name] == 0, (name, codes[name], text[-2000:])
        bad = [ln for ln in text.splitlines() if any(b in ln for b in BAD_LOG)]
        assert not bad, (name, bad[:5])
