"""The package's Fast DDS profile: its XML, who writes it, and (in subprocesses) that Fast DDS applies it.

The DDS tests show both sides of ``ignore_local_endpoints``: a reader and a
writer of one process no longer match (the price, and the proof that the
profile is read), and the emulator started by its ``main`` (which sets it)
still serves every biobot's parameters and node name to another process.
"""
from __future__ import annotations

import subprocess
import sys
import textwrap
import time
import xml.etree.ElementTree as ET

import pytest
from ros_support import next_domain_id, ros_env, stop

from swarm_topo_ros.defaults import ROS, biobot_name
from swarm_topo_ros.fastdds_profile import (
    DEFAULT_TAG_TOPICS,
    FASTDDS_SHM_DEFAULTS,
    NO_PROFILE_ENV,
    PROFILE_ENV,
    ensure_profile,
    profile_configured,
    profile_xml,
    shm_bytes_needed,
    shm_sizes,
    write_profile,
)

NS = {"f": "http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"}


def _property(root) -> dict[str, str]:
    return {p.findtext("f:name", namespaces=NS): p.findtext("f:value", namespaces=NS)
            for p in root.iterfind(".//f:property", NS)}


def test_reader_limits_only_by_default():
    root = ET.fromstring(profile_xml(1234))
    assert root.find("f:participant", NS) is None
    reader = root.find("f:data_reader", NS)
    assert reader.get("is_default_profile") == "true"
    assert reader.findtext(".//f:max_samples", namespaces=NS) == "1234"
    assert reader.findtext(".//f:max_samples_per_instance", namespaces=NS) == "1234"


def test_no_local_matching_is_a_default_participant_property():
    root = ET.fromstring(profile_xml(ROS.tag_qos_depth, ignore_local_endpoints=True))
    part = root.find("f:participant", NS)
    assert part is not None and part.get("is_default_profile") == "true"
    assert _property(root) == {"fastdds.ignore_local_endpoints": "true"}
    assert root.findtext(".//f:max_samples", namespaces=NS) == str(ROS.tag_qos_depth)


def test_the_shared_memory_transport_replaces_the_builtin_ones_with_udp_beside_it():
    root = ET.fromstring(profile_xml(ROS.tag_qos_depth, shm_transport=True, udp_interfaces=("127.0.0.1",)))
    shm, udp = root.findall("f:transport_descriptors/f:transport_descriptor", NS)
    assert (shm.findtext("f:type", namespaces=NS), udp.findtext("f:type", namespaces=NS)) == ("SHM", "UDPv4")
    assert shm.findtext("f:segment_size", namespaces=NS) == str(ROS.shm_segment_bytes)
    assert shm.findtext("f:port_queue_capacity", namespaces=NS) == str(ROS.shm_port_queue_capacity)
    assert [a.text for a in udp.iterfind("f:interfaceWhiteList/f:address", NS)] == ["127.0.0.1"]
    rtps = root.find("f:participant/f:rtps", NS)
    assert [t.text for t in rtps.iterfind("f:userTransports/f:transport_id", NS)] == [
        shm.findtext("f:transport_id", namespaces=NS), udp.findtext("f:transport_id", namespaces=NS)]
    assert rtps.findtext("f:useBuiltinTransports", namespaces=NS) == "false"
    assert _property(root) == {}  # local matching is a setting of its own
    both = ET.fromstring(profile_xml(shm_transport=True, ignore_local_endpoints=True))
    assert _property(both) == {"fastdds.ignore_local_endpoints": "true"}
    assert both.find("f:transport_descriptors/f:transport_descriptor/f:interfaceWhiteList", NS) is None
    assert ET.fromstring(profile_xml()).find("f:transport_descriptors", NS) is None


def test_the_shared_memory_grows_with_the_square_of_the_swarm_from_fast_dds_own_sizes():
    assert shm_sizes(ROS.shm_reference_biobots) == (ROS.shm_segment_bytes, ROS.shm_port_queue_capacity)
    assert shm_sizes(250) == (8 * 1024 * 1024, 32768)  # the 250-biobot runs measured (docs/ros_graph.md)
    assert shm_sizes(500) == (32 * 1024 * 1024, 131072)
    assert shm_sizes(2) == shm_sizes(12) == FASTDDS_SHM_DEFAULTS  # never below Fast DDS's own
    sizes = [shm_sizes(n) for n in range(1, 1200, 7)]
    assert all(b[0] >= a[0] and b[1] >= a[1] for a, b in zip(sizes, sizes[1:]))  # monotone
    assert all(x & (x - 1) == 0 for s in sizes for x in s)  # powers of two
    # the queue holds about twice the burst, 263,264 x (n / 1000)^2 tags, at every size measured
    assert all(shm_sizes(n)[1] >= 1.99 * 263_264 * (n / 1000) ** 2 for n in (250, 500, 1000))
    root = ET.fromstring(profile_xml(shm_transport=True, shm_biobots=250))
    assert root.findtext(".//f:segment_size", namespaces=NS) == str(8 * 1024 * 1024)
    assert root.findtext(".//f:port_queue_capacity", namespaces=NS) == "32768"
    with pytest.raises(ValueError, match="biobots"):
        shm_sizes(0)


def test_the_shared_memory_a_run_needs_bounds_the_files_fast_dds_wrote():
    # port files measured in /dev/shm: 10,527,920 B at 32,768 descriptors (250 biobots), 159,384,096 B at 524,288
    for biobots, port_file in ((250, 10_527_920), (1000, 159_384_096)):
        assert shm_bytes_needed(biobots, 1) >= shm_sizes(biobots)[0] + port_file
        assert shm_bytes_needed(biobots, 1) <= 1.1 * (shm_sizes(biobots)[0] + port_file)  # not wildly above
    assert shm_bytes_needed(250, 6) == 6 * shm_bytes_needed(250, 1)


def test_write_is_idempotent_and_replaces_other_text(tmp_path):
    path = tmp_path / "p.xml"
    path.write_text("old")
    write_profile(path, 10)
    assert path.read_text() == profile_xml(10)
    mtime = path.stat().st_mtime_ns
    time.sleep(0.01)
    write_profile(path, 10)
    assert path.stat().st_mtime_ns == mtime
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.xml"]


def test_the_tag_writers_alone_lose_their_piggyback_heartbeats():
    """One ``data_writer`` profile per tag shard topic, named as rmw_fastrtps looks it up; no default
    writer profile, so phases, barcodes, parameter replies and the single tag topic keep Fast DDS's
    heartbeats."""
    root = ET.fromstring(profile_xml(ROS.tag_qos_depth, tag_writer_topics=("/encounter_tags", "/encounter_tags/shard_7")))
    writers = root.findall("f:data_writer", NS)
    assert [w.get("profile_name") for w in writers] == ["/encounter_tags", "/encounter_tags/shard_7"]
    assert all(w.get("is_default_profile") is None for w in writers)
    assert [w.findtext("f:qos/f:disable_heartbeat_piggyback", namespaces=NS) for w in writers] == ["true", "true"]
    assert ROS.tag_topic not in DEFAULT_TAG_TOPICS and "/encounter_tags/shard_3" in DEFAULT_TAG_TOPICS
    names = {w.get("profile_name") for w in ET.fromstring(profile_xml()).findall("f:data_writer", NS)}
    assert names == set(DEFAULT_TAG_TOPICS)


def test_the_launcher_names_every_shard_of_its_run(tmp_path, monkeypatch):
    from swarm_topo_ros.launch.prepare import child_env

    for k in (*PROFILE_ENV, NO_PROFILE_ENV, "RMW_IMPLEMENTATION"):
        monkeypatch.delenv(k, raising=False)
    env = child_env(0, tmp_path, tag_shards=6)
    root = ET.parse(env[PROFILE_ENV[0]]).getroot()
    names = {w.get("profile_name") for w in root.findall("f:data_writer", NS)}
    assert names == {f"/encounter_tags/shard_{k}" for k in range(6)}
    # every launched run gets the shared memory sized for its biobots, its UDP on localhost (the run's
    # discovery range)
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    assert [a.text for a in root.iterfind(".//f:interfaceWhiteList/f:address", NS)] == ["127.0.0.1"]
    assert root.findtext(".//f:segment_size", namespaces=NS) == str(ROS.shm_segment_bytes)
    single = ET.parse(child_env(0, tmp_path, tag_shards=1, biobots=250)[PROFILE_ENV[0]]).getroot()
    assert ROS.tag_topic not in {w.get("profile_name") for w in single.findall("f:data_writer", NS)}
    assert single.findtext(".//f:segment_size", namespaces=NS) == str(shm_sizes(250)[0])
    assert single.findtext(".//f:port_queue_capacity", namespaces=NS) == str(shm_sizes(250)[1])
    assert [a.text for a in single.iterfind(".//f:interfaceWhiteList/f:address", NS)] == ["127.0.0.1"]


_TOPIC_PROFILE = textwrap.dedent("""
    import time, rclpy
    from std_msgs.msg import String
    rclpy.init()
    node = rclpy.create_node("topic_profile")
    probe = rclpy.create_node("probe")
    node.create_publisher(String, "/encounter_tags", 10)
    node.create_publisher(String, "/barcodes", 10)
    end = time.monotonic() + 5.0
    while time.monotonic() < end and not (probe.get_publishers_info_by_topic("/encounter_tags")
                                          and probe.get_publishers_info_by_topic("/barcodes")):
        time.sleep(0.05)
    for t in ("/encounter_tags", "/barcodes"):
        print(t, probe.get_publishers_info_by_topic(t)[0].qos_profile.deadline.nanoseconds)
""")


def test_rmw_fastrtps_gives_a_publisher_the_profile_named_after_its_topic(tmp_path):
    """What the tag writers' profile relies on: the writer of "/encounter_tags" gets the ``data_writer``
    profile of that name and the writer of "/barcodes" does not (shown with a deadline, which discovery
    carries; the piggyback setting it carries too is not visible from outside)."""
    text = profile_xml(100, tag_writer_topics=("/encounter_tags",)).replace(
        "<disable_heartbeat_piggyback>", "<deadline><period><sec>7</sec><nanosec>0</nanosec></period></deadline>"
        "<disable_heartbeat_piggyback>")
    (tmp_path / "p.xml").write_text(text)
    env = ros_env(tmp_path, next_domain_id())
    env.pop(PROFILE_ENV[1], None)
    env[PROFILE_ENV[0]] = str(tmp_path / "p.xml")
    out = subprocess.run([sys.executable, "-c", _TOPIC_PROFILE], env=env, capture_output=True, text=True,
                         timeout=60)
    assert out.returncode == 0, out.stderr[-2000:]
    got = dict(line.split() for line in out.stdout.splitlines() if line.startswith("/"))
    assert got["/encounter_tags"] == str(7 * 10**9)
    assert got["/barcodes"] != str(7 * 10**9)


@pytest.mark.parametrize("env", [{PROFILE_ENV[0]: "/x.xml"}, {PROFILE_ENV[1]: "/x.xml"},
                                 {"RMW_IMPLEMENTATION": "rmw_cyclonedds_cpp"}])
def test_a_configured_profile_or_another_rmw_wins(tmp_path, env):
    before = dict(env)
    assert profile_configured(env)
    assert ensure_profile(env, path=tmp_path / "p.xml") is None
    assert env == before and not (tmp_path / "p.xml").exists()


def test_the_opt_out_leaves_fast_dds_defaults(tmp_path):
    env = {NO_PROFILE_ENV: "1"}
    assert ensure_profile(env, path=tmp_path / "p.xml") is None
    assert env == {NO_PROFILE_ENV: "1"} and not (tmp_path / "p.xml").exists()


def test_ensure_points_the_environment_at_the_file(tmp_path):
    env: dict[str, str] = {}
    path = ensure_profile(env, ignore_local_endpoints=True, path=tmp_path / "p.xml")
    assert env == {PROFILE_ENV[0]: str(path)}
    assert path.read_text() == profile_xml(ROS.tag_qos_depth, ignore_local_endpoints=True)


_SAME_PROCESS = textwrap.dedent("""
    import time, rclpy
    from std_msgs.msg import String
    rclpy.init()
    node = rclpy.create_node("same_process")
    pub = node.create_publisher(String, "/same_process_topic", 10)
    node.create_subscription(String, "/same_process_topic", lambda m: None, 10)
    end = time.monotonic() + 3.0
    while time.monotonic() < end and pub.get_subscription_count() == 0:
        rclpy.spin_once(node, timeout_sec=0.05)
    print(pub.get_subscription_count())
""")


@pytest.mark.parametrize("ignore_local", [False, True])
def test_fast_dds_reads_the_profile(tmp_path, ignore_local):
    """A reader of the writer's own process matches, unless the profile says not to."""
    env = ros_env(tmp_path, next_domain_id())
    env.pop(PROFILE_ENV[1], None)
    env[PROFILE_ENV[0]] = str(write_profile(tmp_path / "p.xml", 100, ignore_local_endpoints=ignore_local))
    out = subprocess.run([sys.executable, "-c", _SAME_PROCESS], env=env, capture_output=True, text=True,
                         timeout=60)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.split()[-1] == ("0" if ignore_local else "1")


def test_emulator_main_keeps_parameters_and_names_reachable(tmp_path, ros_context, executor):
    """``emulator`` main without local matching: another process lists, describes, gets and sets a biobot's
    parameters (the services ``ros2 param`` uses) and sees every biobot node (``ros2 node list``)."""
    import os

    from rclpy.parameter import Parameter
    from rclpy.parameter_client import AsyncParameterClient
    from ros_support import spin_until

    agents = 12
    domain = ros_context.get_domain_id()
    env = ros_env(tmp_path, domain)
    for k in (*PROFILE_ENV, NO_PROFILE_ENV):
        env.pop(k, None)
    env["TMPDIR"] = str(tmp_path)  # ensure_profile's file goes here
    log = open(tmp_path / "emulator.err", "wb")
    proc = subprocess.Popen([sys.executable, "-m", "swarm_topo_ros.nodes.emulator", "--ros-args",
                             "-p", f"agents:={agents}", "-p", "arena:=d1", "-p", "realtime_factor:=1.0",
                             "-p", "log_period:=1000.0"], env=env, stdout=subprocess.DEVNULL, stderr=log)
    node = __import__("rclpy").create_node("probe", context=ros_context)
    executor.add_node(node)
    try:
        name = biobot_name(agents - 1)

        def all_biobots_seen() -> bool:
            names = {n for n, _ in node.get_node_names_and_namespaces()}
            return {biobot_name(i) for i in range(agents)} <= names

        assert spin_until(executor, all_biobots_seen, timeout=60.0), (tmp_path / "emulator.err").read_text()[-2000:]
        written = [p for p in os.listdir(tmp_path) if p.startswith("swarm_topo_fastdds") and "no_local" in p]
        assert written, os.listdir(tmp_path)
        client = AsyncParameterClient(node, name)
        assert spin_until(executor, client.services_are_ready, timeout=30.0)

        def call(fut):
            assert spin_until(executor, fut.done, timeout=10.0)
            return fut.result()

        assert "tau_exit" in call(client.list_parameters()).result.names
        assert call(client.describe_parameters(["tau_exit"])).descriptors[0].name == "tau_exit"
        assert call(client.get_parameters(["tau_exit"])).values[0].double_value == pytest.approx(7.69)
        assert call(client.set_parameters([Parameter("tau_exit", value=0.0)])).results[0].successful
        assert call(client.get_parameters(["tau_exit"])).values[0].double_value == 0.0
        refused = call(client.set_parameters([Parameter("tau_exit", value=-1.0)])).results[0]
        assert not refused.successful and refused.reason
    finally:
        node.destroy_node()
        stop(proc)
        log.close()
