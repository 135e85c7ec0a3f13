"""The emulator's run loop: spin until the duration, then flush the writers and wait for the recorder.

:func:`run_emulator` is :meth:`EmulatorNode.run <swarm_topo_ros.nodes.emulator.EmulatorNode.run>`: it starts
the stepping inside an executor and spins that executor, so every node in it (the emulator, its biobots,
any other) is served between steps.  At the end it waits up to ``flush_timeout`` wall s for the
subscribers to acknowledge every tag and status (a writer that exits takes the samples no reader has
yet with it) and, with ``recorder_hold``, up to ``ROS.recorder_end_timeout`` wall s for the recorder's
bag to hold the last tag.
"""
from __future__ import annotations

import time

from rclpy.duration import Duration

from swarm_topo_ros.defaults import ROS

__all__ = ["run_emulator", "flush", "wait_for_recorder"]


def run_emulator(emu, executor, *, wall_timeout: float | None = None,
                 flush_timeout: float = ROS.emulator_flush_timeout, should_stop=None) -> bool:
    """Spin ``executor`` until ``emu``'s duration (True), shutdown, ``should_stop()`` or ``wall_timeout`` s
    (False); a failed step is raised as ``RuntimeError``."""
    emu.start(executor)
    deadline = None if wall_timeout is None else time.perf_counter() + wall_timeout
    while emu.context.ok() and not emu.done and not (should_stop is not None and should_stop()):
        if deadline is not None and time.perf_counter() > deadline:
            break
        executor.spin_once(timeout_sec=0.1)
    if emu.steps and not emu.done:
        emu.write_timing()  # stopped early: the stepping so far
    if emu.error is not None:
        raise RuntimeError(f"emulator step failed at t = {emu.t} s") from emu.error
    if emu.done:
        emu.log_progress()
        emu.get_logger().info(f"duration {emu.duration} s reached after {emu.steps} steps")
        flush(emu, executor, flush_timeout)
        wait_for_recorder(emu, executor, ROS.recorder_end_timeout, should_stop)
    return emu.done


def wait_for_recorder(emu, executor, timeout: float, should_stop=None) -> bool:
    """With ``recorder_hold``: serve callbacks until the recorder's bag holds every published tag
    (True), or ``timeout`` wall s (False, logged with what the bag lacks)."""
    end = time.perf_counter() + timeout
    while (behind := emu.gate.recorder_behind(emu.t, emu.tags_published)) is not None:
        if time.perf_counter() > end or not emu.context.ok() or (should_stop is not None and should_stop()):
            emu.get_logger().warning(f"run over, but {behind} after {timeout:g} s")
            return False
        executor.spin_once(timeout_sec=0.05)
    return True


def flush(emu, executor, timeout: float = ROS.emulator_flush_timeout) -> bool:
    """Serve callbacks until every tag and status ``emu`` published is acknowledged (or ``timeout`` s)."""
    end = time.perf_counter() + timeout
    pubs = emu.publishers_to_flush()
    while time.perf_counter() < end and emu.context.ok():
        executor.spin_once(timeout_sec=0.01)
        if all(p.wait_for_all_acked(Duration(seconds=0)) for p in pubs):
            return True
    return False
