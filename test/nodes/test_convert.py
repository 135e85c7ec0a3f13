"""Estimate -> Barcode message -> dict (nodes/convert.py): what the controller and summary.json read."""
import numpy as np

from swarm_topo_ros.control.phase_record import betti_pair
from swarm_topo_ros.nodes.convert import barcode_to_dict, estimate_to_barcode
from swarm_topo_ros.topology.estimate_record import TopologyEstimate
from swarm_topo_ros.topology.persistence import Barcode


def _estimate(previous_betti):
    return TopologyEstimate(betti=(2, 2), barcode=Barcode.empty(), threshold=3.0, filtration_end=20.0,
                            window=(100.0, 140.0), n_events_window=900, n_events_used=900, n_landmarks=0, nu=1,
                            landmark_index=np.zeros(0, np.int64), landmark_distances=np.zeros((0, 0)),
                            edges=np.zeros((0, 0)), covering_radius=0.0, confidence=0.8,
                            previous_window=(60.0, 100.0), previous_betti=previous_betti)


def test_the_confirming_windows_betti_numbers_travel_with_the_barcode():
    grown = estimate_to_barcode(_estimate((1, 1)), motion="WF")
    d = barcode_to_dict(grown)
    assert list(grown.previous_betti) == [1, 1] and d["previous_betti"] == [1, 1] and d["betti"] == [2, 2]
    assert _estimate((1, 1)).grown_trace and not _estimate((2, 2)).grown_trace
    # an estimate with no confirming window sends an empty list, which reads back as "none"
    none = barcode_to_dict(estimate_to_barcode(_estimate(None)))
    assert none["previous_betti"] == [] and betti_pair(none["previous_betti"]) is None


def test_the_pieces_of_the_complex_travel_as_its_bars_that_never_die():
    """A joined estimate (beta_0 1, two pieces: ``join_met_pieces``) still shows its pieces in the message."""
    import dataclasses

    from swarm_topo_ros.nodes.convert import barcode_pieces

    bars = Barcode(h0=np.array([[0.0, np.inf], [0.0, np.inf], [0.0, 1.5]]), h1=np.array([[1.0, 4.0]]),
                   filtration_end=20.0)
    msg = estimate_to_barcode(dataclasses.replace(_estimate(None), betti=(1, 1), barcode=bars), motion="RW")
    assert barcode_pieces(msg) == 2 and list(msg.betti) == [1, 1]
    assert barcode_pieces(estimate_to_barcode(_estimate(None))) == 0  # no bars at all
