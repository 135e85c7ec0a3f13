"""Exact comparison of two runs' barcodes (recorded vs replayed), pure: plain dicts, no rclpy.

A barcode is the dict of :func:`swarm_topo_ros.nodes.convert.barcode_to_dict`:
``window`` ``[t0, t1]`` (sim time, s), ``phase_end`` (bool), ``betti``
(list of int), ``verdict`` (str, optional) and ``barcode`` with ``h0`` /
``h1``: lists of ``[birth, death]`` intervals (shape ``(k, 2)``).  Two
barcodes of the same window and phase-end flag must agree on all of these
exactly (no tolerance: a replay feeds the same events to the same code).
"""
from __future__ import annotations

__all__ = ["barcode_key", "compare_barcodes"]


def barcode_key(d: dict) -> tuple:
    """What must be identical between two runs' barcodes: window, phase-end flag, betti, verdict, intervals."""
    return (tuple(d["window"]), d["phase_end"], tuple(d["betti"]), d.get("verdict", ""),
            tuple(map(tuple, d["barcode"]["h0"])), tuple(map(tuple, d["barcode"]["h1"])))


def _index(items: list[dict]) -> dict[tuple, tuple]:
    """``(window, phase_end) -> barcode_key`` (a later barcode of the same window replaces an earlier one)."""
    return {(tuple(d["window"]), d["phase_end"]): barcode_key(d) for d in items}


def compare_barcodes(recorded: list[dict], replayed: list[dict]) -> dict:
    """Match barcodes by ``(window, phase_end)``; report those missing, extra or different.

    Returns (JSON-native): ``recorded`` / ``replayed`` (distinct windows), ``identical`` (count),
    ``different`` / ``missing_in_replay`` / ``extra_in_replay`` (each a list of ``[t0, t1, phase_end]``),
    ``match`` (True iff there are recorded barcodes, none missing, extra or different).
    """
    a, b = _index(recorded), _index(replayed)

    def where(k: tuple) -> list:
        return list(k[0]) + [k[1]]

    return {"recorded": len(a), "replayed": len(b), "identical": sum(1 for k in a if k in b and a[k] == b[k]),
            "different": [where(k) for k in a if k in b and a[k] != b[k]],
            "missing_in_replay": [where(k) for k in a if k not in b],
            "extra_in_replay": [where(k) for k in b if k not in a],
            "match": bool(a) and a == b}
