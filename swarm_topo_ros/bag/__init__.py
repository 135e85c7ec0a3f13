"""rosbag2 bags of the node graph: writing, reading, repair (pure: no rclpy at import).

One concept per module:

- :mod:`.types` - message definitions and RIHS01 hashes as rosbag2 stores them;
- :mod:`.writer` - :class:`BagWriter` (metadata.yaml v9 + MCAP, the Jazzy default);
- :mod:`.mcap_scan` - a linear MCAP scan that survives a cut-off file;
- :mod:`.bag` - :class:`Bag` (an opened bag: topics, counts, messages), :class:`BagError`;
- :mod:`.open` - :func:`open_bag` (which backend reads the bag, is it complete);
- :mod:`.decode` - :func:`read_tags`, :func:`read_events`, :func:`read_statuses`, :func:`read_phases`;
- :mod:`.coverage` - does a bag hold every published tag (:func:`bag_shortfall`; the recorder's account);
- :mod:`.info` - :func:`bag_info`, :func:`format_info` (``swarm-topo bag-info``);
- :mod:`.repair` - :func:`repair_bag` (``swarm-topo bag-repair``);
- :mod:`.compare` - :func:`compare_barcodes` (recorded vs replayed barcodes, ``swarm-topo replay``);
- :mod:`.preload` - preloading a restarted base station from a bag (its ``seed_bag`` parameter).

Log times are the recorder's *receive* time (wall clock, ns since the epoch),
as ``ros2 bag record`` stamps them; the sim time of each message is in the
message itself (tag / status stamps), and the analysis uses only that.
Topic names are ``defaults.ROS``'s, time conversions :mod:`swarm_topo_ros.timebase`'s.
"""
from .bag import Bag, BagError, BagTopic, BagTopicError
from .coverage import Shortfall, bag_shortfall
from .decode import read_events, read_phases, read_statuses, read_tags
from .info import bag_info, format_info
from .open import open_bag
from .repair import repair_bag
from .types import BARCODE_TYPE, CLOCK_TYPE, PHASE_TYPE, STATUS_TYPE, TAG_TYPE
from .writer import BagWriteError, BagWriter

__all__ = ["Bag", "BagError", "BagTopic", "BagTopicError", "BagWriteError", "BagWriter", "Shortfall", "bag_info",
           "bag_shortfall", "format_info", "open_bag", "read_events", "read_phases", "read_statuses", "read_tags", "repair_bag",
           "BARCODE_TYPE", "CLOCK_TYPE", "PHASE_TYPE", "STATUS_TYPE", "TAG_TYPE"]
