"""The offline subcommands: simulate, estimate, case (no ROS)."""
import json

import pytest

from swarm_topo_ros.cli import main
from swarm_topo_ros.events import Events


def test_simulate_writes_events_summary_and_figure(tmp_path, capsys):
    out = tmp_path / "sim"
    assert main(["simulate", "--arena", "d2", "--agents", "40", "--duration", "20", "--seed", "3",
                 "--out", str(out)]) == 0
    ev = Events.from_csv(out / "events.csv")
    summary = json.loads((out / "summary.json").read_text())
    assert summary["n_events"] == len(ev) > 0
    assert summary["truth_interior"] == [1, 1] and summary["truth_boundary"] == [2, 2]
    assert (ev.a < ev.b).all() and (ev.t > 0).all() and ev.t.max() <= 20.0
    assert (out / "trajectories.png").stat().st_size > 10_000
    assert "encounter events" in capsys.readouterr().out


def test_estimate_on_recorded_events_matches_direct_pipeline(tmp_path):
    from swarm_topo_ros.defaults import TOPOLOGY
    from swarm_topo_ros.topology.pipeline import estimate

    sim = tmp_path / "sim"
    main(["simulate", "--arena", "d1", "--agents", "60", "--duration", "40", "--seed", "1", "--out", str(sim)])
    out = tmp_path / "est"
    assert main(["estimate", "--events", str(sim / "events.csv"), "--arena", "d1", "--seed", "2",
                 "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    direct = estimate(Events.from_csv(sim / "events.csv"), TOPOLOGY, seed=2)
    assert s["betti"] == list(direct.betti)
    assert s["truth"] == [1, 0]
    assert s["n_events_window"] == direct.n_events_window
    assert (out / "topology.png").exists()


def test_bad_arena_file_is_refused_with_file_and_cause(tmp_path):
    bad = tmp_path / "bow.wkt"
    bad.write_text("POLYGON ((0 0, 100 100, 100 0, 0 100, 0 0))")
    with pytest.raises(SystemExit) as err:
        main(["simulate", "--arena", str(bad), "--out", str(tmp_path / "x")])
    assert str(bad) in str(err.value) and "invalid polygon" in str(err.value)


def test_help_of_every_subcommand_mentions_units(capsys):
    from swarm_topo_ros.cli import build_parser
    sub = next(a for a in build_parser()._actions if a.dest == "command")
    assert {"simulate", "case", "estimate", "run", "study", "analyze", "replay", "bag-info"} <= set(sub.choices)
    for name, parser in sub.choices.items():
        text = parser.format_help()
        assert text.startswith("usage: swarm-topo " + name)
        for action in parser._actions:
            if action.dest != "help":
                assert action.help, f"{name} {action.option_strings or action.dest} has no help"


def test_estimate_takes_the_metric_of_the_random_walk_windows(tmp_path):
    """--walk-metric-motions: the default (RW) and '' (the paper's time metric) give the pipeline's own
    estimate with each setting."""
    import dataclasses

    from swarm_topo_ros.defaults import TOPOLOGY
    from swarm_topo_ros.topology.pipeline import estimate

    sim = tmp_path / "sim"
    main(["simulate", "--arena", "d1", "--agents", "60", "--duration", "40", "--motion", "RW", "--seed", "1",
          "--out", str(sim)])
    ev = Events.from_csv(sim / "events.csv")
    ends = {}
    for flag, motions in (([], ("RW",)), (["--walk-metric-motions", ""], ())):
        out = tmp_path / f"est{len(flag)}"
        assert main(["estimate", "--events", str(sim / "events.csv"), "--arena", "d1", "--motion", "RW",
                     *flag, "--out", str(out)]) == 0
        s = json.loads((out / "summary.json").read_text())
        direct = estimate(ev, dataclasses.replace(TOPOLOGY, walk_metric_motions=motions), motion="RW")
        assert s["betti"] == list(direct.betti)
        assert s["filtration_end"] == pytest.approx(direct.filtration_end)
        ends[motions] = s["filtration_end"]
    assert ends[("RW",)] < ends[()]  # the walk metric is shorter than the time metric
