"""What a phase's barcodes say about passages (control/phase_record.py)."""
import math

from swarm_topo_ros.control.phase_record import complex_pieces, splits_free_space


def test_a_split_is_more_than_one_component_or_more_than_one_piece_of_the_complex():
    assert splits_free_space([2, 0]) and splits_free_space((1, 1), pieces=2)
    assert not splits_free_space([1, 3]) and not splits_free_space([1, 0], pieces=1) and not splits_free_space([])


def test_pieces_are_the_bars_that_never_die():
    assert complex_pieces([math.inf, 2.5, math.inf, 0.1]) == 2
    assert complex_pieces(d for d in (1.0, 3.0)) == 0 and complex_pieces([]) == 0
