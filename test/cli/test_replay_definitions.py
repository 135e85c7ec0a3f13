"""``swarm-topo replay``: barcodes recorded with an older ``Barcode`` definition are replayed, not compared."""
from types import SimpleNamespace

from swarm_topo_ros.bag.bag import BagTopic
from swarm_topo_ros.bag.types import BARCODE_TYPE, type_hash
from swarm_topo_ros.cli.replay import older_barcode_definition
from swarm_topo_ros.defaults import ROS


def _bag(type_hash_: str, typ: str = BARCODE_TYPE):
    return SimpleNamespace(topics={ROS.barcode_topic: BagTopic(ROS.barcode_topic, typ, 3, type_hash_)})


def test_only_another_hash_of_the_barcode_type_is_an_older_definition():
    now = type_hash(BARCODE_TYPE)
    assert now.startswith("RIHS01_") and older_barcode_definition(_bag(now)) is None
    old = "RIHS01_" + "0" * 64
    why = older_barcode_definition(_bag(old))
    assert why is not None and old in why and now in why and "not compared" in why
    # no hash recorded (a bag written by a tool that does not store it), no barcodes, or another type: no claim
    assert older_barcode_definition(_bag("")) is None
    assert older_barcode_definition(SimpleNamespace(topics={})) is None
    assert older_barcode_definition(_bag(old, "std_msgs/msg/String")) is None
