"""Shared helpers of the ROS tests: isolated DDS domains, rclpy contexts, spinning, an emulator, a recorder.

Import it by name from any test (``from ros_support import spin_until``):
pytest imports ``test/conftest.py`` with ``test/`` prepended to the module
search path (its default "prepend" import mode, no ``__init__.py`` here), so
no path edits are needed.  The fixtures
``ros_context`` and ``executor`` are in ``test/conftest.py``.

Importing this module needs neither rclpy nor swarm_topo_msgs (they are
imported inside the functions that use them), so the pure tests run
without ROS.

Isolation:

* :func:`next_domain_id` is the one domain-id allocator of the test suite.
  Ids are in ``DOMAIN_LO..DOMAIN_HI`` (valid for Fast DDS's port mapping,
  clear of the default domain 0); every id it returns is reserved for the
  rest of the process with an advisory lock file, so no two calls of one
  run, and no two concurrent runs on this machine, get the same id (until
  the range is used up; then it reuses this process's own ids, oldest
  first).  Ids handed to subprocesses (``--domain-id``, ``ROS_DOMAIN_ID``)
  come from the same allocator.
* discovery on localhost only (``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``)
  and ROS logs in a temp dir: set for the whole session by
  ``test/conftest.py``, per subprocess by :func:`ros_env`, per process by
  :func:`set_process_env`.
"""
from __future__ import annotations

import itertools
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: Domain ids handed out: 10..232 (232 is the largest id Fast DDS maps to ports; 0..9 are left to people).
DOMAIN_LO, DOMAIN_HI = 10, 232
_SPAN = DOMAIN_HI - DOMAIN_LO + 1
_LOCK_DIR = Path(tempfile.gettempdir()) / "swarm_topo_ros-test-domains"
_counter = itertools.count()
_held: dict[int, object] = {}  # domain id -> its open, locked lock file (kept until the process exits)
_order: list[int] = []  # ids returned, in order


def _reserve(domain: int) -> bool:
    """Lock ``domain`` for this process; False if another process holds it."""
    import fcntl

    try:
        _LOCK_DIR.mkdir(mode=0o1777, exist_ok=True)
        fh = open(_LOCK_DIR / f"{domain}.lock", "a")
    except OSError:
        return True  # no lock dir: fall back to the pid/counter spread alone
    try:
        fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        fh.close()
        return False
    _held[domain] = fh
    return True


def next_domain_id() -> int:
    """A ROS domain id no earlier call of this process and no other live test process uses.

    The search starts at an offset derived from the pid and a counter (so
    concurrent runs spread out); each id found free is locked until this
    process exits.
    """
    n = next(_counter)
    start = (os.getpid() * 7 + n) % _SPAN
    for k in range(_SPAN):
        domain = DOMAIN_LO + (start + k) % _SPAN
        if domain not in _held and domain not in _order and _reserve(domain):
            _order.append(domain)
            return domain
    # the range is used up: reuse this process's ids (the oldest belong to long-finished tests)
    return _order[n % len(_order)] if _order else DOMAIN_LO + start


def ros_env(tmp: Path, domain: int, **extra: str) -> dict:
    """The environment of a ROS subprocess: ``domain``, localhost discovery, logs under ``tmp/ros_log``."""
    env = dict(os.environ)
    env.update(ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
               ROS_LOG_DIR=str(tmp / "ros_log"), PYTHONUNBUFFERED="1", **extra)
    env.pop("ROS_LOCALHOST_ONLY", None)
    return env


def set_process_env(tmp: Path, domain: int) -> None:
    """Same isolation for in-process nodes (rclpy reads these at init); restored after each test by conftest."""
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    os.environ["ROS_LOG_DIR"] = str(tmp / "ros_log")
    os.environ["ROS_DOMAIN_ID"] = str(domain)


def make_context(log_dir=None):
    """A fresh rclpy context on its own domain (the caller shuts it down: ``rclpy.try_shutdown(context=ctx)``)."""
    import rclpy

    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    if log_dir is not None:
        os.environ.setdefault("ROS_LOG_DIR", str(log_dir))
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=next_domain_id())
    return ctx


# --- spinning ---------------------------------------------------------------------------------------------

def spin_until(executor, predicate, timeout: float = 10.0, step: float = 0.01) -> bool:
    """Spin ``executor`` (one event per call) until ``predicate()`` or ``timeout`` wall s."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        executor.spin_once(timeout_sec=step)
    return bool(predicate())


def spin_for(executor, seconds: float) -> None:
    """Spin ``executor`` for ``seconds`` wall s."""
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        executor.spin_once(timeout_sec=0.01)


def run_graph(ctx, executor, base_params=None, **emu_params):
    """An emulator (``emu_params``; ``min_tag_subscribers`` 1, ``log_period`` 1000 s) and a base station
    (``base_params``) in one executor, run to the emulator's duration, every tag confirmed and every barcode
    computed; returns ``(emulator, base station)``, for the caller to destroy."""
    from rclpy.parameter import Parameter

    from swarm_topo_ros.nodes.base_station import BaseStationNode
    from swarm_topo_ros.nodes.emulator import EmulatorNode

    emu_params = {"log_period": 1000.0, "min_tag_subscribers": 1, **emu_params}
    emu = EmulatorNode(context=ctx, parameter_overrides=[Parameter(k, value=v) for k, v in emu_params.items()])
    bs = BaseStationNode(context=ctx, parameter_overrides=[Parameter(k, value=v)
                                                            for k, v in (base_params or {}).items()])
    for n in [*emu.all_nodes(), bs]:
        executor.add_node(n)
    assert emu.run(executor, wall_timeout=120.0), "the emulator did not reach its duration"
    assert spin_until(executor, lambda: bs.tracker.confirmed == emu.t, timeout=20.0)
    assert bs.wait_idle(60.0)
    spin_for(executor, 0.1)
    return emu, bs


def wait_until(pred, timeout: float, period: float = 0.05) -> bool:
    """Poll ``pred()`` (no spinning) until true or ``timeout`` wall s."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if pred():
            return True
        time.sleep(period)
    return pred()


# --- processes --------------------------------------------------------------------------------------------

def start_recorder(bag: Path, env: dict, *, flush_period: float = 0.2, log: Path | None = None,
                   **params) -> subprocess.Popen:
    """The recorder node as a process writing ``bag`` (``params``: more of its parameters)."""
    cmd = [sys.executable, "-m", "swarm_topo_ros.nodes.recorder", str(bag), "--ros-args",
           "-p", f"flush_period:={flush_period}"]
    for k, v in params.items():
        cmd += ["-p", f"{k}:={v}"]
    out = open(log, "w") if log else subprocess.DEVNULL
    return subprocess.Popen(cmd, env=env, stdout=out, stderr=subprocess.STDOUT)


def end_recording(rec: subprocess.Popen, em: Emulation, *nodes) -> None:
    """A recorded test's cleanup: kill the recorder if it still runs, destroy ``nodes``, close ``em``."""
    if rec.poll() is None:
        rec.kill()
        rec.wait()
    for node in nodes:
        node.destroy_node()
    em.close()


def stop(proc: subprocess.Popen, sig=signal.SIGTERM, timeout: float = 20.0) -> int:
    """Send ``sig`` and wait; kill (and raise) if it does not end in ``timeout`` s."""
    if proc.poll() is None:
        proc.send_signal(sig)
    try:
        return proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
        raise


# --- an in-process emulator -------------------------------------------------------------------------------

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
