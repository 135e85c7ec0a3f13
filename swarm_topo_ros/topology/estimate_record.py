"""The record of one estimate (:func:`~.pipeline.estimate`): Betti numbers, bars, verdict, window, and its JSON.

:meth:`TopologyEstimate.to_dict` returns only JSON-native values through the
package's one codec (:func:`swarm_topo_ros.jsonio.json_safe`: an infinite
float as ``"inf"`` / ``"-inf"``, a NaN as ``"nan"``), so
``json.dumps(d, allow_nan=False)`` works; :meth:`TopologyEstimate.from_dict`
reverses it (and reads ``null`` as NaN, as estimates were written before).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..jsonio import from_json_safe, json_safe
from .persistence import Barcode, describe
from .significance import CONFIDENT, Significance, grown_trace

__all__ = ["TopologyEstimate"]


@dataclass
class TopologyEstimate:
    """The result of :func:`estimate`.

    Attributes:
        betti: (b0, b1) persistent Betti numbers.
        barcode: the full :class:`Barcode` (filtration values in s).
        threshold: minimum length of a persistent finite bar, s (with
            ``per_component``: the threshold of the largest component).
        filtration_end: largest finite lazy-witness edge value, s.
        window: (t0, t1) the event window used, s.
        n_events_window: events in the window.
        n_events_used: witnesses (subsample of the window events).
        n_landmarks: landmarks actually chosen (may be < the parameter).
        nu: lazy witness parameter.
        landmark_index: (n_l,) int64 indices of the landmarks into the window
            events (``events.in_window(t0, t1)`` order).
        landmark_distances: (n_l, n_l) graph distances between landmarks, s.
        edges: (n_l, n_l) lazy witness edge values, s (inf = never enters).
        covering_radius: max over witnesses of the distance to the nearest
            landmark, s (inf if a component received no landmark).
        timings: seconds per stage: graph, maxmin, witness, persistence.
        witness_distances: (n_l, n_w) landmark-to-witness distances, s (kept
            for pictures; left out of :meth:`to_dict` unless asked).
        n_components_kept: event-graph components that passed
            ``min_component_fraction``.
        n_events_kept: window events in those components.
        verdict: ``"confident"`` or ``"undetermined"`` (topology/significance.py).
        confidence: in [0, 1], >= 0.5 exactly when confident.
        reasons: why undetermined (empty when confident).
        previous_window, previous_betti: the disjoint window before that
            confirmed (or not) the result, and its Betti numbers; None when
            there was no room for it or confirmation is off.
        significance: the full :class:`.significance.Significance`.
        subsample_betti: the Betti numbers of each witness subsample the window's vote computed, in seed
            order (empty: one subsample, ``TopologyParams.subsamples`` = 1).
        previous: the estimate of the previous window itself (not serialised).
    """

    betti: tuple[int, int]
    barcode: Barcode
    threshold: float
    filtration_end: float
    window: tuple[float, float]
    n_events_window: int
    n_events_used: int
    n_landmarks: int
    nu: int
    landmark_index: np.ndarray
    landmark_distances: np.ndarray
    edges: np.ndarray
    covering_radius: float
    timings: dict[str, float] = field(default_factory=dict)
    witness_distances: np.ndarray | None = None
    n_components_kept: int = 0
    n_events_kept: int = 0
    verdict: str = CONFIDENT
    confidence: float = 1.0
    reasons: list[str] = field(default_factory=list)
    previous_window: tuple[float, float] | None = None
    previous_betti: tuple[int, int] | None = None
    significance: Significance | None = None
    subsample_betti: list[tuple[int, int]] = field(default_factory=list)
    previous: TopologyEstimate | None = None

    @property
    def grown_trace(self) -> bool:
        """Confident only as a growing wall trace: a lower bound on the boundary circles
        (:func:`.significance.grown_trace`)."""
        return grown_trace(self.betti, self.previous_betti, self.verdict)

    @property
    def description(self) -> str:
        """e.g. "1 component, 1 hole"."""
        return describe(self.betti)

    def to_dict(self, include_witness_distances: bool = False) -> dict:
        """JSON-native dict (inf -> "inf", nan -> "nan"; see the module docstring)."""
        d = {
            "betti": list(self.betti),
            "description": self.description,
            "barcode": {"h0": self.barcode.h0, "h1": self.barcode.h1,
                        "filtration_end": self.barcode.filtration_end},
            "threshold": self.threshold,
            "filtration_end": self.filtration_end,
            "window": list(self.window),
            "n_events_window": self.n_events_window,
            "n_events_used": self.n_events_used,
            "n_landmarks": self.n_landmarks,
            "nu": self.nu,
            "landmark_index": self.landmark_index,
            "landmark_distances": self.landmark_distances,
            "edges": self.edges,
            "covering_radius": self.covering_radius,
            "timings": dict(self.timings),
            "n_components_kept": self.n_components_kept,
            "n_events_kept": self.n_events_kept,
            "verdict": self.verdict,
            "confidence": self.confidence,
            "reasons": list(self.reasons),
            "previous_window": None if self.previous_window is None else list(self.previous_window),
            "previous_betti": None if self.previous_betti is None else list(self.previous_betti),
            "subsample_betti": [list(b) for b in self.subsample_betti],
        }
        if include_witness_distances and self.witness_distances is not None:
            d["witness_distances"] = self.witness_distances
        return json_safe(d)

    @classmethod
    def from_dict(cls, d: dict) -> TopologyEstimate:
        """Inverse of :meth:`to_dict`."""
        bc = d["barcode"]

        def arr(x, shape2=None) -> np.ndarray:
            a = np.asarray(from_json_safe(x), dtype=np.float64)
            return a.reshape(-1, shape2) if shape2 else a

        n_l = int(d["n_landmarks"])
        wd = d.get("witness_distances")
        return cls(
            betti=(int(d["betti"][0]), int(d["betti"][1])),
            barcode=Barcode(arr(bc["h0"], 2), arr(bc["h1"], 2), float(from_json_safe(bc["filtration_end"]))),
            threshold=float(from_json_safe(d["threshold"])),
            filtration_end=float(from_json_safe(d["filtration_end"])),
            window=(float(from_json_safe(d["window"][0])), float(from_json_safe(d["window"][1]))),
            n_events_window=int(d["n_events_window"]),
            n_events_used=int(d["n_events_used"]),
            n_landmarks=n_l,
            nu=int(d["nu"]),
            landmark_index=np.asarray(d["landmark_index"], dtype=np.int64).reshape(-1),
            landmark_distances=arr(d["landmark_distances"]).reshape(n_l, n_l),
            edges=arr(d["edges"]).reshape(n_l, n_l),
            covering_radius=float(from_json_safe(d["covering_radius"])),
            timings={k: float(v) for k, v in d["timings"].items()},
            witness_distances=None if wd is None else arr(wd).reshape(n_l, -1),
            n_components_kept=int(d.get("n_components_kept", 0)),
            n_events_kept=int(d.get("n_events_kept", 0)),
            verdict=str(d.get("verdict", CONFIDENT)),
            confidence=float(from_json_safe(d.get("confidence", 1.0))),
            reasons=[str(r) for r in d.get("reasons", [])],
            previous_window=None if d.get("previous_window") is None else
            (float(from_json_safe(d["previous_window"][0])), float(from_json_safe(d["previous_window"][1]))),
            previous_betti=None if d.get("previous_betti") is None else
            (int(d["previous_betti"][0]), int(d["previous_betti"][1])),
            subsample_betti=[(int(b[0]), int(b[1])) for b in d.get("subsample_betti", [])],
        )
