"""rosbag2 bags of the node graph: writing, reading, repair (pure: no rclpy at import).

- :mod:`.types` - message definitions and RIHS01 hashes as rosbag2 stores them;
- :mod:`.writer` - :class:`BagWriter` (metadata.yaml v9 + MCAP, the Jazzy default);
- :mod:`.reader` - :func:`open_bag`, :func:`read_events`, :func:`bag_info`, :func:`repair_bag`;
- :mod:`.mcap_scan` - a linear MCAP scan that survives a cut-off file;
- :mod:`.seed` - preloading a restarted base station from a bag.

Log times are the recorder's *receive* time (wall clock, ns since the epoch),
as ``ros2 bag record`` stamps them; the sim time of each message is in the
message itself (tag / status stamps), and the analysis uses only that.
"""
from .reader import (Bag, BagError, BagTopic, BagTopicError, bag_info, format_info, open_bag, read_events,
                     read_phases, read_statuses, read_tags, repair_bag)
from .types import BARCODE_TYPE, CLOCK_TYPE, PHASE_TYPE, STATUS_TYPE, TAG_TYPE
from .writer import BagWriteError, BagWriter

__all__ = ["Bag", "BagError", "BagTopic", "BagTopicError", "BagWriteError", "BagWriter", "bag_info",
           "format_info", "open_bag", "read_events", "read_phases", "read_statuses", "read_tags", "repair_bag",
           "BARCODE_TYPE", "CLOCK_TYPE", "PHASE_TYPE", "STATUS_TYPE", "TAG_TYPE"]
