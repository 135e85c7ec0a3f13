"""Bags that cannot be read: one clear line naming the bag and what is missing, never a rosbags traceback.

A bag directory with metadata.yaml but no MCAP file (copied without it,
deleted) went to the stock reader and printed its traceback in ``bag-info``,
``analyze``, ``replay``, ``bag-repair`` and the base station's ``seed_bag``.
``replay`` of a truncated bag said DIFFERENT without saying the bag was cut off.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("swarm_topo_msgs.msg")
from builtin_interfaces.msg import Time
from rclpy.serialization import serialize_message
from ros_support import next_domain_id, ros_env, set_process_env

from swarm_topo_msgs.msg import EncounterTag
from swarm_topo_ros.bag import BagError, BagWriter, open_bag
from swarm_topo_ros.bag.types import TAG_TYPE
from swarm_topo_ros.cli import main

T0 = 1_700_000_000_000_000_000  # a wall-clock log time, ns


@pytest.fixture
def no_mcap_bag(tmp_path) -> tuple[Path, str]:
    """A closed bag whose .mcap file was removed: (bag directory, the missing file's name)."""
    bag = tmp_path / "bag"
    with BagWriter(bag) as w:
        w.add_topic("/encounter_tags", TAG_TYPE)
        w.write("/encounter_tags", T0, serialize_message(EncounterTag(stamp=Time(sec=1), observer=0, observed=1)))
    (mcap,) = bag.glob("*.mcap")
    mcap.unlink()
    assert (bag / "metadata.yaml").is_file()
    return bag, mcap.name


def test_open_bag_names_the_bag_and_the_missing_file(no_mcap_bag):
    bag, name = no_mcap_bag
    with pytest.raises(BagError) as exc:
        open_bag(bag)
    msg = str(exc.value)
    assert str(bag) in msg and name in msg and "missing" in msg and "metadata.yaml" in msg


@pytest.mark.parametrize("cmd", ["bag-info", "analyze", "replay", "bag-repair"])
def test_cli_on_a_bag_without_mcap_exits_2_with_one_line(cmd, no_mcap_bag, tmp_path, capsys):
    bag, name = no_mcap_bag
    argv = [cmd, str(bag)] + (["--out", str(tmp_path / "out")] if cmd in ("analyze", "replay") else [])
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("swarm-topo: ") and str(bag) in lines[0] and name in lines[0]
    assert "Traceback" not in err and not (tmp_path / "out").exists()


def test_seed_bag_without_mcap_is_a_clear_startup_error(no_mcap_bag, tmp_path):
    bag, name = no_mcap_bag
    env = ros_env(tmp_path, next_domain_id())
    env["SWARM_TOPO_NO_READER_PROFILE"] = "1"
    r = subprocess.run([sys.executable, "-m", "swarm_topo_ros.nodes.base_station", "--ros-args",
                        "-p", f"seed_bag:={bag}"], env=env, capture_output=True, text=True, timeout=60)
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stderr
    errors = [ln for ln in r.stderr.splitlines() if "[ERROR]" in ln]
    assert len(errors) == 1 and "seed_bag" in errors[0] and str(bag) in errors[0] and name in errors[0]


# ------------------------------------------------------------- truncated replay
_WRITER = """
import os, sys
from builtin_interfaces.msg import Time
from rclpy.serialization import serialize_message
from swarm_topo_msgs.msg import Barcode, EncounterTag
from swarm_topo_ros.bag import BagWriter, BARCODE_TYPE, TAG_TYPE
w = BagWriter(sys.argv[1]).open()
w.add_topic('/encounter_tags', TAG_TYPE)
w.add_topic('/barcodes', BARCODE_TYPE)
for k in range(200):
    w.write('/encounter_tags', {t0} + k, serialize_message(EncounterTag(stamp=Time(sec=k // 20), observer=k % 5,
                                                                     observed=5)))
# a barcode of the recorded run; the statuses that made it lossless were lost at the cut
w.write('/barcodes', {t0} + 300, serialize_message(Barcode(window_start=0.0, window_end=10.0, betti=[1, 0])))
w.flush()
for k in range(200, 400):  # never flushed: cut off when the writer dies
    w.write('/encounter_tags', {t0} + k, serialize_message(EncounterTag(stamp=Time(sec=k // 20), observer=1,
                                                                     observed=2)))
if sys.argv[2] == 'cut':
    os._exit(0)
w.close()
"""


def _bag(path: Path, how: str) -> None:
    subprocess.run([sys.executable, "-c", _WRITER.format(t0=T0), str(path), how], check=True, timeout=60,
                   env={**os.environ, "ROS_LOG_DIR": str(path.parent)})


@pytest.mark.parametrize("how", ["cut", "closed"])
def test_replay_says_when_a_different_verdict_comes_from_a_truncated_bag(how, tmp_path, capfd):
    bag = tmp_path / "bag"
    _bag(bag, how)
    assert open_bag(bag).truncated == (how == "cut")
    domain = next_domain_id()
    set_process_env(tmp_path, domain)
    code = main(["replay", str(bag), "--domain-id", str(domain), "--timeout", "60", "--out", str(tmp_path / "out")])
    out = capfd.readouterr().out  # fd-level: the EventsExecutor needs a real stderr (faulthandler)
    verdict = next(ln for ln in out.splitlines() if "the 1 barcodes recorded in the bag" in ln)
    assert code == 1 and "DIFFERENT from" in verdict
    assert ("TRUNCATED" in verdict) == (how == "cut"), verdict
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["bag_truncated"] == (how == "cut") and summary["bag_complete"] == (how == "closed")
