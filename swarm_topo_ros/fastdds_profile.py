"""The Fast DDS XML profile of this package's processes (no rclpy: the launcher writes it too).

Four settings, each measured (``bench/README.md``, "ROS graph"):

- **Reader sample cap.** A Fast DDS reader never holds more than its
  ``max_samples`` unread samples (default 5000) whatever the QoS depth: in one
  process the rest is lost, across processes the writer re-sends it slowly.
  The profile raises it to ``ROS.tag_qos_depth``.
- **No local matching** (``ignore_local_endpoints``, only where asked).  Fast
  DDS matches every new endpoint against every endpoint of its own
  participant, copying each one's proxy data: the cost of creating the
  emulator's 250 biobots (14 endpoints each) grows with the square of the
  endpoints.  The property ``fastdds.ignore_local_endpoints`` skips that
  pairing; the price is that a reader never matches a writer of the *same*
  process.  That holds for every process the launcher starts (each node
  subscribes only to topics published by other processes), and for the
  emulator process (its biobots publish, the readers are elsewhere), not in
  general: in-process graphs (tests, one-executor benches) need it off.
- **No piggyback heartbeats on the tag shard topics** (``ROS.tag_heartbeat_piggyback``).
  A reliable writer sends a heartbeat with each sample, and a reader walks
  its history and its list of matched writers for each one: at 500 biobots
  that was most of the base station's time.  rmw_fastrtps gives a publisher
  the ``data_writer`` profile named after its topic
  ("/encounter_tags/shard_0"), so only the tag writers of a sharded run (more
  than 250 biobots) lose them; phases, barcodes, parameter replies and the
  single tag topic keep the default.  A lost tag is repaired after the
  writers' periodic heartbeat (3 s).
- **A larger shared-memory transport** (``shm_transport``: :func:`shm_sizes` of the run's biobots, from
  ``ROS.shm_segment_bytes`` and ``ROS.shm_port_queue_capacity``; where the launcher writes the profile).
  Fast DDS's default segment and port queue drop tags in the burst of a
  clustered start at 1000 biobots, and their repair then stalled the run; at
  250 the first barcode waited seconds behind the same burst.
  Giving a participant its own transports replaces Fast DDS's built-in ones,
  so the profile lists UDPv4 beside the shared memory, bound to
  ``udp_interfaces`` (the launcher's runs discover on localhost only).

:func:`ensure_profile` points ``FASTRTPS_DEFAULT_PROFILES_FILE`` at the
profile unless a profile file is already configured (the user's wins),
another RMW is chosen, or ``SWARM_TOPO_NO_READER_PROFILE`` is set (Fast DDS's
own defaults, for benchmarks and tests that measure them).
"""
from __future__ import annotations

import os
import tempfile
import zlib
from collections.abc import MutableMapping
from pathlib import Path

from swarm_topo_ros.defaults import ROS
from swarm_topo_ros.protocol.tag_shards import shards_for, tag_topics

#: The tag topics the profile names when not told: the shards of the largest swarm the launcher runs by
#: default (``ROS.max_graph_biobots``).  The single topic of up to 250 biobots is not among them: there the
#: setting was within the run-to-run noise (docs/ros_graph.md), so those runs keep Fast DDS's heartbeats.
DEFAULT_TAG_TOPICS: tuple[str, ...] = tag_topics(shards_for(ROS.max_graph_biobots))

#: The environment variables Fast DDS reads the default profile file from (either one is the user's choice).
PROFILE_ENV = ("FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE")
#: The interfaces the UDP transport beside the shared memory binds to where discovery is localhost's
#: (``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``, as in every run the launcher starts).
LOCALHOST_INTERFACES: tuple[str, ...] = ("127.0.0.1",)
#: Set (to anything non-empty): this package writes no profile, Fast DDS keeps its defaults.
NO_PROFILE_ENV = "SWARM_TOPO_NO_READER_PROFILE"

#: Fast DDS's own shared-memory segment (bytes) and port queue (descriptors): the least :func:`shm_sizes` gives.
FASTDDS_SHM_DEFAULTS: tuple[int, int] = (512 * 1024, 512)


def shm_sizes(biobots: int = ROS.shm_reference_biobots) -> tuple[int, int]:
    """The shared-memory segment (bytes) and port queue (descriptors) for a run of ``biobots`` biobots.

    ``ROS.shm_segment_bytes`` / ``ROS.shm_port_queue_capacity`` times (biobots / ``ROS.shm_reference_biobots``)^2,
    the growth of a clustered start's burst with the swarm at the paper's density (263,264 tags in the first
    15 s at 1000 biobots, 15,700 at 250), each rounded up to a power of two and at least Fast DDS's own
    (:data:`FASTDDS_SHM_DEFAULTS`): 1000 -> 128 MiB / 524,288, 250 -> 8 MiB / 32,768.
    """
    if int(biobots) < 1:
        raise ValueError(f"biobots must be >= 1, got {biobots!r}")
    scale = (int(biobots) / ROS.shm_reference_biobots) ** 2

    def pow2(x: float, floor: int) -> int:
        n = max(int(floor), 1)
        while n < x:
            n *= 2
        return n

    return (pow2(ROS.shm_segment_bytes * scale, FASTDDS_SHM_DEFAULTS[0]),
            pow2(ROS.shm_port_queue_capacity * scale, FASTDDS_SHM_DEFAULTS[1]))


#: Where Fast DDS's shared-memory segments and port files live (Linux).
SHM_DIR = "/dev/shm"
#: Bytes of a shared-memory port file per descriptor of its queue, and its fixed part: an upper bound of the
#: files Fast DDS 2.14 wrote here (10,527,920 B at 32,768 descriptors, 159,384,096 B at 524,288).
SHM_PORT_BYTES_PER_DESCRIPTOR = 320
SHM_PORT_FIXED_BYTES = 512 * 1024


def shm_bytes_needed(biobots: int, participants: int) -> int:
    """Bytes of ``SHM_DIR`` a run of ``biobots`` biobots and ``participants`` DDS participants (processes) may
    use with :func:`shm_sizes`: a segment and a port file each."""
    segment, queue = shm_sizes(biobots)
    return int(participants) * (segment + SHM_PORT_BYTES_PER_DESCRIPTOR * queue + SHM_PORT_FIXED_BYTES)


_PARTICIPANT = """  <participant profile_name="swarm_topo_participant" is_default_profile="true">
    <rtps>
{transports}{properties}    </rtps>
  </participant>
"""
_NO_LOCAL = """      <propertiesPolicy>
        <properties>
          <property>
            <name>fastdds.ignore_local_endpoints</name>
            <value>true</value>
          </property>
        </properties>
      </propertiesPolicy>
"""
_USER_TRANSPORTS = """      <userTransports>
        <transport_id>swarm_topo_shm</transport_id>
        <transport_id>swarm_topo_udp</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
"""
_TRANSPORTS = """  <transport_descriptors>
    <transport_descriptor>
      <transport_id>swarm_topo_shm</transport_id>
      <type>SHM</type>
      <segment_size>{segment}</segment_size>
      <port_queue_capacity>{queue}</port_queue_capacity>
    </transport_descriptor>
    <transport_descriptor>
      <transport_id>swarm_topo_udp</transport_id>
      <type>UDPv4</type>
{whitelist}    </transport_descriptor>
  </transport_descriptors>
"""

_READER = """  <data_reader profile_name="swarm_topo_default_reader" is_default_profile="true">
    <topic>
      <resourceLimitsQos>
        <max_samples>{n}</max_samples>
        <max_samples_per_instance>{n}</max_samples_per_instance>
      </resourceLimitsQos>
    </topic>
  </data_reader>
"""


_TAG_WRITER = """  <data_writer profile_name="{topic}">
    <qos>
      <disable_heartbeat_piggyback>true</disable_heartbeat_piggyback>
    </qos>
  </data_writer>
"""


def profile_xml(max_samples: int = ROS.tag_qos_depth, ignore_local_endpoints: bool = False,
                tag_writer_topics: tuple[str, ...] = DEFAULT_TAG_TOPICS, shm_transport: bool = False,
                udp_interfaces: tuple[str, ...] = (), shm_biobots: int = ROS.shm_reference_biobots) -> str:
    """The profile text: a default reader holding ``max_samples`` unread samples; with
    ``ignore_local_endpoints`` and/or ``shm_transport`` a default participant that does not match its own
    endpoints and/or uses the shared-memory transport sized for ``shm_biobots`` biobots (:func:`shm_sizes`)
    with UDPv4 beside it (bound to ``udp_interfaces``, any interface when
    empty); and (unless ``ROS.tag_heartbeat_piggyback``) a writer profile without piggyback heartbeats for
    each of ``tag_writer_topics`` (fully qualified names, as rmw_fastrtps looks them up)."""
    writers = "" if ROS.tag_heartbeat_piggyback else "".join(
        _TAG_WRITER.format(topic=t) for t in dict.fromkeys(tag_writer_topics))
    transports = participant = ""
    if shm_transport:
        whitelist = "".join(f"        <interfaceWhiteList><address>{a}</address></interfaceWhiteList>\n"
                            for a in udp_interfaces)
        segment, queue = shm_sizes(shm_biobots)
        transports = _TRANSPORTS.format(segment=segment, queue=queue, whitelist=whitelist)
    if shm_transport or ignore_local_endpoints:
        participant = _PARTICIPANT.format(transports=_USER_TRANSPORTS if shm_transport else "",
                                          properties=_NO_LOCAL if ignore_local_endpoints else "")
    body = transports + participant + _READER.format(n=int(max_samples)) + writers
    return ('<?xml version="1.0" encoding="UTF-8" ?>\n'
            '<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">\n' + body + "</profiles>\n")


def write_profile(path: Path | str, max_samples: int = ROS.tag_qos_depth,
                  ignore_local_endpoints: bool = False, tag_writer_topics: tuple[str, ...] = DEFAULT_TAG_TOPICS,
                  shm_transport: bool = False, udp_interfaces: tuple[str, ...] = (),
                  shm_biobots: int = ROS.shm_reference_biobots) -> Path:
    """Write :func:`profile_xml` to ``path`` (atomically; left alone when it already holds that text)."""
    path = Path(path)
    text = profile_xml(max_samples, ignore_local_endpoints, tag_writer_topics, shm_transport, udp_interfaces,
                       shm_biobots)
    try:
        if path.read_text() == text:
            return path
    except OSError:
        pass
    tmp = path.with_name(f"{path.name}.{os.getpid()}")
    tmp.write_text(text)
    os.replace(tmp, path)
    return path


def profile_configured(env: MutableMapping[str, str] | None = None) -> bool:
    """True when ``env`` (default ``os.environ``) already names a profile file or chooses another RMW."""
    env = os.environ if env is None else env
    return any(env.get(k) for k in PROFILE_ENV) or env.get("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp") != "rmw_fastrtps_cpp"


def ensure_profile(env: MutableMapping[str, str] | None = None, *, max_samples: int = ROS.tag_qos_depth,
                   ignore_local_endpoints: bool = False, path: Path | str | None = None,
                   tag_writer_topics: tuple[str, ...] = DEFAULT_TAG_TOPICS, shm_transport: bool = False,
                   udp_interfaces: tuple[str, ...] = (), shm_biobots: int = ROS.shm_reference_biobots
                   ) -> Path | None:
    """Point ``env`` (default ``os.environ``; before ``rclpy.init``) at this package's profile
    (:func:`profile_xml`'s settings).

    Nothing is done (None) when :func:`profile_configured` or ``NO_PROFILE_ENV`` is set.  ``path``
    defaults to one file per setting in the temp directory.  Returns the path.
    """
    env = os.environ if env is None else env
    if profile_configured(env) or env.get(NO_PROFILE_ENV):
        return None
    if path is None:
        tag = ("_no_local" if ignore_local_endpoints else "") + (f"_shm{int(shm_biobots)}" if shm_transport else "")
        if tuple(tag_writer_topics) != DEFAULT_TAG_TOPICS or udp_interfaces:
            tag += f"_{zlib.crc32(' '.join((*tag_writer_topics, '|', *udp_interfaces)).encode()):08x}"
        path = Path(tempfile.gettempdir()) / f"swarm_topo_fastdds_{int(max_samples)}{tag}.xml"
    written = write_profile(path, max_samples, ignore_local_endpoints, tag_writer_topics, shm_transport,
                            udp_interfaces, shm_biobots)
    env[PROFILE_ENV[0]] = str(written)
    return written
