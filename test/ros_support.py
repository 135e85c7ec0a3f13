"""Helpers for the bag / recorder / replay tests: isolated DDS, an in-process emulator, a recorder process.

Isolation: every call of :func:`unique_domain` gives a ROS domain id not used
before by this test process (spread by pid so parallel test runs of other
people on this machine rarely meet), ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``
and ``ROS_LOG_DIR`` under the test's tmp dir.
"""
from __future__ import annotations

import itertools
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

_counter = itertools.count()


def unique_domain() -> int:
    """A domain id in 1..200, different for each call in this process."""
    return 1 + (os.getpid() * 13 + next(_counter) * 7) % 200


def ros_env(tmp: Path, domain: int) -> dict:
    env = dict(os.environ)
    env.update(ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
               ROS_LOG_DIR=str(tmp / "ros_log"), PYTHONUNBUFFERED="1")
    env.pop("ROS_LOCALHOST_ONLY", None)
    return env


def set_process_env(tmp: Path, domain: int) -> None:
    """Same isolation for in-process nodes (rclpy reads these at init)."""
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    os.environ["ROS_LOG_DIR"] = str(tmp / "ros_log")
    os.environ["ROS_DOMAIN_ID"] = str(domain)


def start_recorder(bag: Path, env: dict, *, flush_period: float = 0.2, log: Path | None = None) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "swarm_topo_ros.nodes.recorder", str(bag), "--ros-args",
           "-p", f"flush_period:={flush_period}"]
    out = open(log, "w") if log else subprocess.DEVNULL
    return subprocess.Popen(cmd, env=env, stdout=out, stderr=subprocess.STDOUT)


def stop(proc: subprocess.Popen, sig=signal.SIGTERM, timeout: float = 20.0) -> int:
    if proc.poll() is None:
        proc.send_signal(sig)
    try:
        return proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
        raise


class Emulation:
    """An in-process emulator (own rclpy context) whose biobots' published tags are logged.

    Attributes:
        published: list of (t_ns, observer, observed) in publish order.
        tags_published: the emulator's cumulative count.
    """

    def __init__(self, domain: int, **params) -> None:
        import rclpy
        from rclpy.parameter import Parameter

        from swarm_topo_ros.nodes.emulator import EmulatorNode

        self.ctx = rclpy.Context()
        rclpy.init(context=self.ctx, domain_id=domain)
        overrides = []
        for k, v in params.items():
            t = {bool: Parameter.Type.BOOL, int: Parameter.Type.INTEGER, float: Parameter.Type.DOUBLE,
                 str: Parameter.Type.STRING}[type(v)]
            overrides.append(Parameter(k, t, v))
        self.node = EmulatorNode(context=self.ctx, parameter_overrides=overrides)
        self.published: list[tuple[int, int, int]] = []
        for b in self.node.biobots:
            b.publish_tags = self._logged(b)
        from rclpy.experimental import EventsExecutor

        self.executor = EventsExecutor(context=self.ctx)
        for nd in self.node.all_nodes():
            self.executor.add_node(nd)

    def _logged(self, biobot):
        orig = biobot.publish_tags

        def publish_tags(t_ns, observed):
            observed = list(observed)
            self.published.extend((int(t_ns), biobot.index, int(o)) for o in observed)
            return orig(t_ns, observed)

        return publish_tags

    @property
    def tags_published(self) -> int:
        return self.node.tags_published

    def run(self, wall_timeout: float = 60.0) -> bool:
        return self.node.run(self.executor, wall_timeout=wall_timeout, flush_timeout=5.0)

    def close(self) -> None:
        import rclpy

        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.ctx)


def wait_until(pred, timeout: float, period: float = 0.05) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if pred():
            return True
        time.sleep(period)
    return pred()
