"""The repository built as a colcon workspace, as a ROS 2 user builds it (issue 14, part 1).

A temporary workspace gets ``src/swarm_topo_ros`` = the repository's files
(what a clone holds: ``git ls-files`` tracked + untracked-not-ignored) and is
built once, with the README's command and colcon's defaults (isolated
install space)::

    colcon build --base-paths src src/swarm_topo_ros/msg_defs

colcon, ament_cmake and rosidl come from PyPI (``make setup`` installs them
in .venv; nothing is fetched at test time).  The build environment is what a
user of that venv has after ``source .venv/bin/activate``: the venv's bin
first on PATH and no ROS environment sourced (``AMENT_PREFIX_PATH`` unset),
which is what makes msg_defs/CMakeLists.txt locate the pip ROS prefix
itself.  Then the checks a ROS user relies on: the ament index entries of both
packages, the console scripts under ``lib/swarm_topo_ros/`` (where
``ros2 run`` looks), ``install/setup.bash`` making ``swarm_topo_msgs`` and
``swarm_topo_ros`` importable from the install space, and a node started from
the install space answering on DDS.

Underlay: with the pip ROS, the "underlay" is the venv, and its wheels put
their libraries on ``LD_LIBRARY_PATH`` by re-executing the interpreter
(``ros_wheels_bootstrapper``), in an arbitrary order and *ahead* of what
``setup.bash`` set.  The venv also holds a pip-built ``swarm_topo_msgs``
(``make setup``), so the C libraries of the messages could come from either
copy.  The runtime checks therefore source the venv as an underlay first
(``LD_LIBRARY_PATH`` = the wheels' library dirs and the bootstrapper's guard
set, as ``source /opt/ros/jazzy/setup.bash`` would set it), so that
``install/setup.bash`` puts the install space first, and assert that every
``swarm_topo_msgs`` shared object mapped comes from the install space.  One
check runs without that underlay and asserts only where the Python modules
come from.
"""
from __future__ import annotations

import ast
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

rclpy = pytest.importorskip("rclpy")

from ros_support import next_domain_id

pytestmark = pytest.mark.slow

REPO = Path(__file__).resolve().parents[2]
VENV = Path(sys.prefix)
VENV_BIN = VENV / "bin"
PACKAGES = ("swarm_topo_msgs", "swarm_topo_ros")
BUILD_CMD = ["colcon", "build", "--base-paths", "src", "src/swarm_topo_ros/msg_defs"]
#: environment of a ROS/colcon shell that must not leak into the "fresh shell" of the test
_DROP = ("AMENT_PREFIX_PATH", "CMAKE_PREFIX_PATH", "COLCON_PREFIX_PATH", "PYTHONPATH", "LD_LIBRARY_PATH",
         "_ROS_WHEELS_BOOTSTRAP_COMPLETE", "ROS_DOMAIN_ID", "ROS_LOCALHOST_ONLY", "BASH_ENV", "ENV",
         "COLCON_HOME", "COLCON_DEFAULTS_FILE", "COLCON_LOG_PATH", "CMAKE_ARGS", "MAKEFLAGS")


def declared_console_scripts() -> list[str]:
    """The console script names of setup.py's ``entry_points["console_scripts"]``."""
    tree = ast.parse((REPO / "setup.py").read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Dict):
            for key, value in zip(node.keys, node.values):
                if isinstance(key, ast.Constant) and key.value == "console_scripts":
                    return [ast.literal_eval(e).split("=")[0].strip() for e in value.elts]
    raise AssertionError("no console_scripts in setup.py")


def copy_sources(dst: Path) -> None:
    """The repository's files as a clone has them (tracked + untracked not ignored)."""
    try:
        out = subprocess.run(["git", "-C", str(REPO), "ls-files", "-z", "--cached", "--others",
                              "--exclude-standard"], check=True, capture_output=True).stdout
        files = [f for f in out.decode().split("\0") if f]
    except (OSError, subprocess.CalledProcessError):
        files = []
    if not files:  # not a git checkout (e.g. an unpacked archive)
        shutil.copytree(REPO, dst, ignore=shutil.ignore_patterns(
            ".git", ".venv", "build", "install", "log", "out", "__pycache__", "*.egg-info", ".pytest_cache"))
        return
    for rel in files:
        src = REPO / rel
        if src.is_file():  # skips files deleted in the work tree
            (dst / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dst / rel)


def fresh_shell_env(tmp: Path) -> dict:
    """A shell with the venv activated and nothing ROS sourced."""
    env = {k: v for k, v in os.environ.items() if k not in _DROP}
    env["PATH"] = f"{VENV_BIN}{os.pathsep}{env.get('PATH', '/usr/bin:/bin')}"
    env["VIRTUAL_ENV"] = str(VENV)
    env["COLCON_HOME"] = str(tmp / "colcon_home")  # no user defaults.yaml / mixins
    env["ROS_LOG_DIR"] = str(tmp / "ros_log")
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["PYTHONUNBUFFERED"] = "1"
    return env


def underlay_env(tmp: Path) -> dict:
    """``fresh_shell_env`` with the venv sourced as the ROS underlay (see the module docstring)."""
    env = fresh_shell_env(tmp)
    probe = subprocess.run(
        [str(VENV_BIN / "python"), "-c", "import ros_wheels_bootstrapper as b; print(b.get_ros_paths())"],
        env=dict(env, _ROS_WHEELS_BOOTSTRAP_COMPLETE="1"), capture_output=True, text=True)
    if probe.returncode == 0:  # the pip ROS wheels; on a real ROS install there is nothing to do
        env["LD_LIBRARY_PATH"] = probe.stdout.strip()
        env["_ROS_WHEELS_BOOTSTRAP_COMPLETE"] = "1"
    return env


class Workspace:
    def __init__(self, root: Path, tmp: Path) -> None:
        self.root = root
        self.tmp = tmp
        self.install = root / "install"
        self.setup_bash = self.install / "setup.bash"
        self.returncode: int | None = None
        self.output = ""
        self.seconds = 0.0

    def require_built(self) -> None:
        if self.returncode != 0:
            pytest.fail(f"colcon build failed (exit {self.returncode}); its output:\n{self.output[-6000:]}")

    def sourced(self, script: str, env: dict, timeout: float = 120.0) -> subprocess.CompletedProcess:
        """``bash -c 'source install/setup.bash && SCRIPT'`` in ``env``."""
        return subprocess.run(["bash", "-c", f'source "{self.setup_bash}" && {script}'], cwd=self.root,
                              env=env, capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def ws(tmp_path_factory) -> Workspace:
    """The workspace, built once by colcon."""
    if shutil.which("colcon", path=str(VENV_BIN)) is None:
        pytest.fail(f"colcon is not installed in {VENV} (requirements.txt has it: run `make setup`)")
    tmp = tmp_path_factory.mktemp("colcon")
    w = Workspace(tmp / "ws", tmp)
    copy_sources(w.root / "src" / "swarm_topo_ros")
    t0 = time.monotonic()
    try:
        res = subprocess.run(BUILD_CMD, cwd=w.root, env=fresh_shell_env(tmp), capture_output=True, text=True,
                             timeout=900)
        w.returncode, w.output = res.returncode, res.stdout + res.stderr
    except subprocess.TimeoutExpired as exc:
        w.returncode, w.output = -1, f"timed out after {exc.timeout} s\n{exc.stdout or ''}{exc.stderr or ''}"
    w.seconds = time.monotonic() - t0
    (tmp / "colcon_build.out").write_text(w.output)
    return w


@pytest.fixture(scope="module")
def probe(ws) -> dict:
    """What a Python started after ``source install/setup.bash`` (venv as underlay) sees, as JSON."""
    ws.require_built()
    code = r"""
import json, os, shutil, sys
import rclpy.serialization
import swarm_topo_msgs.msg as m
import swarm_topo_ros
from ament_index_python.packages import get_package_prefix, get_packages_with_prefixes, get_resource
rclpy.serialization.serialize_message(m.Barcode())  # loads the message's type support
maps = sorted({l.split()[-1] for l in open('/proc/self/maps') if 'swarm_topo_msgs' in l and '.so' in l})
print(json.dumps(dict(
    python=sys.executable, which_python=shutil.which('python'),
    msgs=m.__file__, ros=swarm_topo_ros.__file__, maps=maps,
    prefixes=get_packages_with_prefixes(),
    ros_prefix=get_package_prefix('swarm_topo_ros'),
    interfaces=get_resource('rosidl_interfaces', 'swarm_topo_msgs')[0].split(),
    env={k: os.environ.get(k, '') for k in ('AMENT_PREFIX_PATH', 'PYTHONPATH', 'LD_LIBRARY_PATH')})))
"""
    res = ws.sourced(f"python -c {_sh_quote(code)}", underlay_env(ws.tmp))
    assert res.returncode == 0, res.stdout + res.stderr
    return json.loads(res.stdout.strip().splitlines()[-1])


def _sh_quote(s: str) -> str:
    return "'" + s.replace("'", "'\"'\"'") + "'"


def _under(path: str, root: Path) -> bool:
    return Path(path).resolve().is_relative_to(root.resolve())


def test_colcon_build_exits_0_and_builds_both_packages(ws):
    ws.require_built()
    assert "Summary: 2 packages finished" in ws.output, ws.output[-3000:]
    print(f"colcon build: {ws.seconds:.1f} s")


def test_isolated_install_space_and_ament_index(ws):
    ws.require_built()
    for pkg in PACKAGES:
        prefix = ws.install / pkg
        assert (prefix / "share" / "ament_index" / "resource_index" / "packages" / pkg).is_file()
        assert (prefix / "share" / pkg / "package.xml").is_file()
        assert (prefix / "share" / pkg / "package.bash").is_file()
    for setup in ("setup.bash", "local_setup.bash", "setup.sh"):
        assert (ws.install / setup).is_file()
    # the interface package: its messages are registered for rosidl (ros2 interface list) and installed
    assert (ws.install / "swarm_topo_msgs/share/ament_index/resource_index/rosidl_interfaces/swarm_topo_msgs"
            ).is_file()
    assert (ws.install / "swarm_topo_msgs/share/swarm_topo_msgs/msg/Barcode.msg").is_file()
    assert list((ws.install / "swarm_topo_msgs/lib").glob("libswarm_topo_msgs__rosidl_typesupport_c.so"))
    # the launch script of the Python package
    assert (ws.install / "swarm_topo_ros/share/swarm_topo_ros/launch_scripts/swarm_launch.py").is_file()


def test_console_scripts_are_where_ros2_run_looks(ws):
    ws.require_built()
    lib = ws.install / "swarm_topo_ros" / "lib" / "swarm_topo_ros"
    declared = declared_console_scripts()
    assert {"emulator", "base_station", "controller", "adaptive_controller", "recorder"} <= set(declared)
    for name in declared:
        exe = lib / name
        assert exe.is_file() and os.access(exe, os.X_OK), f"{exe} missing or not executable"
        shebang = exe.read_text().splitlines()[0]
        interpreter = Path(shebang[2:].split()[0])
        assert shebang.startswith("#!") and interpreter.exists(), shebang


def test_setup_bash_makes_both_packages_importable_from_the_install_space(ws, probe):
    # the Python of the sourced shell is the venv's (it has rclpy)
    assert Path(probe["which_python"]).parent == VENV_BIN, probe
    assert _under(probe["msgs"], ws.install / "swarm_topo_msgs"), probe["msgs"]
    assert _under(probe["ros"], ws.install / "swarm_topo_ros"), probe["ros"]
    # every swarm_topo_msgs shared object in the process (C type support and Python extensions) is the
    # install space's, not the venv's pip-built copy
    assert probe["maps"], "no swarm_topo_msgs library was loaded"
    assert all(_under(p, ws.install / "swarm_topo_msgs") for p in probe["maps"]), probe["maps"]
    # the ament index seen at run time (ros2 run / launch / get_package_share_directory)
    for pkg in PACKAGES:
        assert probe["prefixes"].get(pkg) == str(ws.install / pkg), probe["prefixes"]
    assert {"msg/Barcode.msg", "msg/EncounterTag.msg"} <= set(probe["interfaces"]), probe["interfaces"]


def test_setup_bash_without_an_underlay_still_imports_from_the_install_space(ws):
    """A shell with just the venv on PATH: the Python modules come from the install space.

    (Which copy of the messages' C libraries the wheels' bootstrapper puts first
    is arbitrary here; see the module docstring.)
    """
    ws.require_built()
    code = "import swarm_topo_msgs.msg as m, swarm_topo_ros as r; print(m.__file__); print(r.__file__)"
    res = ws.sourced(f"python -c {_sh_quote(code)}", fresh_shell_env(ws.tmp))
    assert res.returncode == 0, res.stdout + res.stderr
    msgs, ros = res.stdout.strip().splitlines()[-2:]
    assert _under(msgs, ws.install / "swarm_topo_msgs"), msgs
    assert _under(ros, ws.install / "swarm_topo_ros"), ros


def test_node_from_the_install_space_answers_on_dds(ws, probe):
    from rcl_interfaces.srv import ListParameters
    from rclpy.executors import SingleThreadedExecutor

    # the executable as `ros2 run swarm_topo_ros base_station` resolves it: <prefix>/lib/<package>/<exe>
    exe = Path(probe["ros_prefix"]) / "lib" / "swarm_topo_ros" / "base_station"
    assert _under(str(exe), ws.install) and exe.is_file(), exe
    name = f"colcon_probe_{os.getpid()}"
    domain = next_domain_id()  # the suite's allocator: no other test of this run is on it
    env = dict(underlay_env(ws.tmp), ROS_DOMAIN_ID=str(domain))
    log = (ws.tmp / "base_station.log").open("w")
    node_proc = subprocess.Popen(
        ["bash", "-c", 'source "$1" && exec "$2" --ros-args -r __node:="$3"', "bash", str(ws.setup_bash), str(exe),
         name], cwd=ws.root, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)

    def node_log() -> str:
        log.flush()
        return (ws.tmp / "base_station.log").read_text()[-4000:]

    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    executor = SingleThreadedExecutor(context=ctx)
    try:
        client_node = rclpy.create_node(f"colcon_probe_client_{os.getpid()}", context=ctx,
                                        enable_rosout=False, start_parameter_services=False)
        executor.add_node(client_node)
        t0 = time.monotonic()
        while name not in client_node.get_node_names():
            assert node_proc.poll() is None, f"base_station exited with {node_proc.returncode}:\n{node_log()}"
            assert time.monotonic() - t0 < 90, f"{name} not discovered in 90 s:\n{node_log()}"
            executor.spin_once(timeout_sec=0.2)
        discovered = time.monotonic() - t0

        # a request/reply round trip: the node's parameter service lists base_station's parameters
        client = client_node.create_client(ListParameters, f"/{name}/list_parameters")
        assert client.wait_for_service(timeout_sec=30), node_log()
        fut = client.call_async(ListParameters.Request())
        executor.spin_until_future_complete(fut, timeout_sec=30)
        assert fut.done(), f"no ListParameters reply:\n{node_log()}"
        assert {"n_events", "n_landmarks", "barcode_period"} <= set(fut.result().result.names)

        # it speaks the install space's interfaces ...
        t1 = time.monotonic()
        while True:  # endpoint discovery may trail the participant's by a moment
            pubs = dict(client_node.get_publisher_names_and_types_by_node(name, "/"))
            if any(t == ["swarm_topo_msgs/msg/Barcode"] for t in pubs.values()) or time.monotonic() - t1 > 10:
                break
            executor.spin_once(timeout_sec=0.2)
        assert any(t == ["swarm_topo_msgs/msg/Barcode"] for t in pubs.values()), pubs
        # ... loaded from the install space
        maps = {ln.split()[-1] for ln in Path(f"/proc/{node_proc.pid}/maps").read_text().splitlines()
                if "swarm_topo_msgs" in ln and ".so" in ln}
        assert maps and all(_under(p, ws.install / "swarm_topo_msgs") for p in maps), maps
        print(f"{name} discovered on domain {domain} after {discovered:.2f} s")

        node_proc.send_signal(signal.SIGINT)
        assert node_proc.wait(timeout=30) == 0, node_log()
    finally:
        executor.shutdown()
        rclpy.try_shutdown(context=ctx)
        if node_proc.poll() is None:
            os.killpg(node_proc.pid, signal.SIGKILL)
            node_proc.wait()
        log.close()
