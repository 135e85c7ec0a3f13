"""Bad options of the offline commands (simulate, estimate, case, analyze, study, replay): refused before any work.

Each must exit with code 2, an argparse-style message (``usage: ...`` then
``swarm-topo CMD: error: argument --OPTION: ...``) naming the option(s), no
traceback, and nothing written.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from swarm_topo_ros.cli import main

# (command and bad options, the option names the message must give)
BAD = [
    # simulate
    (["simulate", "--agents", "0"], ["--agents"]),
    (["simulate", "--agents", "1"], ["--agents"]),
    (["simulate", "--agents", "abc"], ["--agents"]),
    (["simulate", "--duration", "0"], ["--duration"]),
    (["simulate", "--duration", "-1"], ["--duration"]),
    (["simulate", "--duration", "nan"], ["--duration"]),
    (["simulate", "--duration", "inf"], ["--duration"]),
    (["simulate", "--seed", "-1"], ["--seed"]),
    (["simulate", "--dt", "0"], ["--dt"]),
    (["simulate", "--threshold", "nan"], ["--threshold"]),
    (["simulate", "--rearm", "-1"], ["--rearm"]),
    (["simulate", "--duration", "0.05"], ["--duration"]),  # shorter than one --dt step
    # estimate
    (["estimate", "--agents", "0"], ["--agents"]),
    (["estimate", "--duration", "0"], ["--duration"]),
    (["estimate", "--duration", "-1"], ["--duration"]),
    (["estimate", "--duration", "nan"], ["--duration"]),
    (["estimate", "--duration", "inf"], ["--duration"]),
    (["estimate", "--seed", "-1"], ["--seed"]),
    (["estimate", "--n-landmarks", "0"], ["--n-landmarks"]),
    (["estimate", "--n-landmarks", "1"], ["--n-landmarks"]),
    (["estimate", "--window", "-3"], ["--window"]),
    (["estimate", "--window", "nan"], ["--window"]),
    (["estimate", "--window", "inf"], ["--window"]),
    (["estimate", "--n-events", "1"], ["--n-events"]),
    (["estimate", "--n-events", "0"], ["--n-events"]),
    (["estimate", "--n-events", "50", "--n-landmarks", "60"], ["--n-events", "--n-landmarks"]),
    (["estimate", "--t-end", "150", "--duration", "100"], ["--t-end", "--duration"]),
    (["estimate", "--t-end", "nan"], ["--t-end"]),
    (["estimate", "--walk-metric-motions", "RW,XX"], ["--walk-metric-motions"]),
    # case
    (["case", "1", "--agents", "0"], ["--agents"]),
    (["case", "1", "--duration", "nan"], ["--duration"]),
    (["case", "1", "--duration", "-1"], ["--duration"]),
    (["case", "1", "--seed", "-1"], ["--seed"]),
    (["case", "1", "--n-events", "0"], ["--n-events"]),
    (["case", "1", "--window", "-3"], ["--window"]),
    # analyze (the bag is never opened)
    (["analyze", "nobag", "--n-landmarks", "0"], ["--n-landmarks"]),
    (["analyze", "nobag", "--n-events", "0"], ["--n-events"]),
    (["analyze", "nobag", "--window", "-3"], ["--window"]),
    (["analyze", "nobag", "--n-landmarks", "0", "--n-events", "0", "--window", "-3"], ["--n-landmarks"]),
    (["analyze", "nobag", "--t-end", "nan"], ["--t-end"]),
    (["analyze", "nobag", "--walk-metric-motions", "walk"], ["--walk-metric-motions"]),
    (["analyze", "nobag", "--period", "0"], ["--period"]),
    (["analyze", "nobag", "--seed", "-1"], ["--seed"]),
    (["analyze", "nobag", "--min-persistence-fraction", "2"], ["--min-persistence-fraction"]),
    (["analyze", "nobag", "--n-events", "10", "--n-landmarks", "20"], ["--n-events", "--n-landmarks"]),
    # study
    (["study", "--seeds", "0"], ["--seeds"]),
    (["study", "--first-seed", "-1"], ["--first-seed"]),
    (["study", "--agents", "0,150"], ["--agents"]),
    (["study", "--n-events", "1"], ["--n-events"]),
    (["study", "--n-landmarks", "0"], ["--n-landmarks"]),
    (["study", "--nu", "3"], ["--nu"]),
    (["study", "--window", "-3"], ["--window"]),
    (["study", "--window", "nan"], ["--window"]),
    (["study", "--duration", "inf"], ["--duration"]),
    # issue 22: numbers that cannot be meant (defaults.LIMITS), on every command that takes them
    (["simulate", "--duration", "1e12"], ["--duration"]),
    (["estimate", "--duration", "1e12"], ["--duration"]),
    (["estimate", "--t-end", "1e12"], ["--t-end"]),
    (["case", "1", "--duration", "1e12"], ["--duration"]),
    (["study", "--duration", "1e12"], ["--duration"]),
    (["study", "--scenario", "generated-map", "--duration", "1e12"], ["--duration"]),
    (["analyze", "nobag", "--t-end", "1e12"], ["--t-end"]),
    (["replay", "nobag", "--timeout", "1e12"], ["--timeout"]),
    (["simulate", "--threshold", "1e12"], ["--threshold"]),  # gave 0 events: every pair in contact from the start
    (["study", "--workers", "-1"], ["--workers"]),
    (["study", "--n-events", "100", "--n-landmarks", "150"], ["--n-events", "--n-landmarks"]),
    (["study", "--n-events", "100,3000", "--n-landmarks", "150"], ["--n-events", "--n-landmarks"]),
    # replay (the bag is never opened, no ROS is started)
    (["replay", "nobag", "--rate", "0"], ["--rate"]),
    (["replay", "nobag", "--domain-id", "300"], ["--domain-id"]),
    (["replay", "nobag", "--domain-id", "-1"], ["--domain-id"]),
    (["replay", "nobag", "--seed", "-1"], ["--seed"]),
    (["replay", "nobag", "--timeout", "nan"], ["--timeout"]),
    (["replay", "nobag", "--barcode-period", "0"], ["--barcode-period"]),
    (["replay", "nobag", "--window", "-3"], ["--window"]),
]


@pytest.mark.parametrize("argv,options", BAD, ids=[" ".join(a) for a, _ in BAD])
def test_bad_option_exits_2_naming_it_before_any_work(argv, options, tmp_path, capsys):
    out = tmp_path / "out"
    with pytest.raises(SystemExit) as exc:
        main([*argv, "--out", str(out)])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith(f"usage: swarm-topo {argv[0]}")
    assert f"swarm-topo {argv[0]}: error: argument {options[0]}: " in err
    for option in options:
        assert option in err
    assert "Traceback" not in err
    assert not out.exists(), "work was done before the options were checked"


def test_from_the_shell_one_message_and_no_traceback(tmp_path):
    r = subprocess.run([sys.executable, "-m", "swarm_topo_ros.cli", "estimate", "--agents", "0", "--out",
                        str(tmp_path / "o")], capture_output=True, text=True, timeout=60,
                       env={**os.environ, "ROS_LOG_DIR": str(tmp_path)})
    assert r.returncode == 2
    assert r.stderr.splitlines()[-1] == ("swarm-topo estimate: error: argument --agents: must be an integer >= 2, "
                                         "got 0")
    assert "Traceback" not in r.stderr and not (tmp_path / "o").exists()


def test_smallest_sensible_values_are_accepted(tmp_path):
    """Two agents, one time step, a window of 0 (= every event), n-events == n-landmarks: all run."""
    out = tmp_path / "sim"
    assert main(["simulate", "--agents", "2", "--duration", "0.1", "--rearm", "0", "--seed", "0",
                 "--out", str(out)]) == 0
    assert json.loads((out / "summary.json").read_text())["agents"] == 2
    est = tmp_path / "est"
    assert main(["estimate", "--events", str(out / "events.csv"), "--window", "0", "--n-events", "2",
                 "--n-landmarks", "2", "--t-end", "0.1", "--out", str(est)]) == 0
    s = json.loads((est / "summary.json").read_text())
    assert s["parameters"]["window"] is None and s["parameters"]["n_events"] == 2
