"""Which bars are features, and how sure the estimate is: verdict and confidence.

The rule (its numbers are fields of :class:`swarm_topo_ros.defaults.TopologyParams`):

Each connected component of the landmark complex is a separate space and is
judged on its own scale ``s``, its filtration end (largest finite lazy-witness
edge value inside it, s), so the rule is scale-free: the same numbers serve a
0.4 m room and a 1.6 m one, D2's short inner wall ring and its outer one.
Within a component, the finite bars of one dimension (H1, and H0 bars of
parts that join late), as fractions ``q_1 >= q_2 >= ...`` of ``s``
(``q_{m+1} = 0``), are cut at a **gap**: the features are the top ``K``,

    K = max { k : q_k >= floor  and  q_k >= gap * q_{k+1} }   (0 if none),

``floor = min_persistence_fraction`` (with ``max_floor`` set, at most
``max_floor / s`` in the interior: a floor in absolute time,
:func:`floor_fraction`) and ``gap = feature_gap``.  Any number
of bars may be features (two similar pillars give two similar bars, above
one gap); bars of the continuum of noise below the cut are not.  This is the
cut of persistence-based clustering (Chazal, Guibas, Oudot, Skraba, J. ACM
2013: the number of clusters is read off a gap in the prominence diagram),
with a floor below which no bar is a feature.

**Ambiguity.**  Points of a persistence diagram close to the decision cannot
be told apart from noise (the band of the confidence sets of Fasy, Lecci,
Rinaldo, Wasserman, Balakrishnan, Singh, Ann. Statist. 2014).  A bootstrap
band (witnesses or landmarks resampled) was measured to be far too narrow
here: the noise loops of the encounter complex are stable features of the
space-time point cloud, bias rather than variance (docs/significance.md).
So the band is a ratio ``ambiguity_band`` around both tests: the cut is
*clear* when ``q_K >= gap * band * q_{K+1}`` and ``q_K >= floor * band``,
and no lower cut nearly qualifies (``q_j >= floor / band`` and
``q_j >= gap / band * q_{j+1}`` for some j > K).  Otherwise the estimate is
``undetermined``.

**Confidence** in [0, 1]: the smallest margin of those tests, in units of
``ln(band)`` (1 = one band clear of every test), mapped to
``0.5 + margin / 2`` (clipped); 0.5 is the verdict's boundary.  Too few
events (``min_events``, ``min_events_per_landmark``) cap it at
``low_data_confidence``.  :func:`confirm` adds the second test of
:mod:`.pipeline`: the same Betti numbers in the disjoint window before;
:func:`check_boundary` a third under wall following: every component of a
boundary is a closed curve; :func:`check_components` a fourth for the
interior: no more components than groups of agents that have not met
(:mod:`.agent_groups`).

**Subsamples.**  With ``subsamples`` = k > 1 each window is estimated on k
seeded witness subsamples (and first landmarks), each judged as above, and
:func:`vote` takes the Betti numbers that ``subsample_quorum`` of them give
(default a majority, k // 2 + 1).  A subsample whose only doubt is the
ambiguity band votes; one with any other reason (too few events, sub-swarms
not mixed, an open boundary) does not.  This is bagging (Breiman, Machine
Learning 1996) of the estimate's one random choice: where the band asks one
subsample to be clear of the cut by a fixed ratio, the vote asks most
subsamples to make the same cut.  Measured (docs/accuracy.md "Session 15"):
a majority is about as permissive as no band at all (more confident
estimates, lower precision); a super-majority (5 of 7) keeps the precision.
The confidence of a voted window is the fraction of its k subsamples that
agree.  Default k = 1: the rule above alone.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..defaults import TOPOLOGY, TopologyParams

__all__ = ["ComponentBars", "Significance", "judge", "floor_fraction", "confirm", "grown_trace", "gap_cut",
           "check_boundary", "check_components", "check_spread", "known_components", "vote", "vote_decided", "quorum", "CONFIDENT",
           "UNDETERMINED", "REASONS"]

CONFIDENT = "confident"
UNDETERMINED = "undetermined"

#: Why an estimate is undetermined (stable strings: summaries and messages carry them).
REASON_FEW_EVENTS = "too few events in the window"
REASON_AMBIGUOUS = "features not separated from noise"
REASON_NO_COMPLEX = "no landmark complex (no events)"
REASON_UNCONFIRMED = "not confirmed by the previous window"
REASON_NO_SECOND = "too little time for a second window"
REASON_OPEN_BOUNDARY = "a wall not yet traced round (fewer loops than components under WF)"
REASON_SOCIAL = "more components than groups of agents that have not met (sub-swarms not yet mixed)"
REASON_UNACCOUNTED = "tags not accounted for by the swarm"
REASON_SPLIT_VOTE = "no majority of the window's subsamples agree"
REASON_PIECES_NO_LOOP = "the complex is in pieces with no loop (holes between the pieces are not seen)"
REASON_UNEVEN = "the swarm is not yet evenly spread (its agents' encounter counts are over-dispersed)"
REASONS = (REASON_FEW_EVENTS, REASON_AMBIGUOUS, REASON_NO_COMPLEX, REASON_UNCONFIRMED, REASON_NO_SECOND,
           REASON_OPEN_BOUNDARY, REASON_SOCIAL, REASON_UNACCOUNTED, REASON_SPLIT_VOTE, REASON_PIECES_NO_LOOP,
           REASON_UNEVEN)


@dataclass(frozen=True)
class ComponentBars:
    """The finite bars of one component of the landmark complex.

    Attributes:
        h1: (k1,) H1 bar lengths, s.
        h0: (k0,) finite H0 bar lengths, s.
        scale: the component's filtration end, s.
    """

    h1: np.ndarray
    h0: np.ndarray
    scale: float

    @staticmethod
    def from_barcode(bc) -> ComponentBars:
        """From the :class:`~swarm_topo_ros.topology.persistence.Barcode` of one component."""
        h0 = bc.h0[np.isfinite(bc.h0[:, 1])]
        return ComponentBars(h1=bc.h1[:, 1] - bc.h1[:, 0], h0=h0[:, 1] - h0[:, 0], scale=float(bc.filtration_end))


@dataclass(frozen=True)
class Significance:
    """A judged estimate.

    Attributes:
        betti: (b0, b1) counted features.
        verdict: ``"confident"`` or ``"undetermined"``.
        confidence: in [0, 1]; >= 0.5 exactly when the verdict is confident.
        reasons: why undetermined (empty when confident), from :data:`REASONS`.
        margin: smallest margin of the tests in units of ln(band) (negative:
            inside the band); inf when there is nothing to test.
    """

    betti: tuple[int, int]
    verdict: str
    confidence: float
    reasons: list[str] = field(default_factory=list)
    margin: float = math.inf

    def to_dict(self) -> dict:
        return {"betti": list(self.betti), "verdict": self.verdict, "confidence": float(self.confidence),
                "reasons": list(self.reasons), "margin": "inf" if math.isinf(self.margin) else float(self.margin)}


def gap_cut(q: np.ndarray, floor: float, gap: float, band: float) -> tuple[int, float]:
    """(K, margin) of one dimension of one component (see the module docstring).

    Args:
        q: bar lengths as fractions of the component's scale, any order.
        floor, gap: the feature tests; band: the ambiguity ratio (> 1).

    Returns:
        the number of features K and the smallest margin of the tests in
        units of ln(band) (inf when there is no bar near any test).
    """
    q = np.sort(np.asarray(q, dtype=np.float64))[::-1]
    m = q.size
    if m == 0:
        return 0, math.inf
    nxt = np.append(q[1:], 0.0)
    with np.errstate(divide="ignore"):
        ratio = np.where(nxt > 0, q / np.where(nxt > 0, nxt, 1.0), np.inf)
    lb = math.log(band)
    ok = (q >= floor) & (ratio >= gap)
    k = int(np.flatnonzero(ok)[-1]) + 1 if ok.any() else 0
    margins = []
    if k:
        margins.append(math.log(ratio[k - 1] / gap) / lb if math.isfinite(ratio[k - 1]) else math.inf)
        margins.append(math.log(q[k - 1] / floor) / lb)
    # every lower cut must fail one of its tests by a band: its margin is the larger of the two failures
    for j in range(k, m):
        fail_floor = math.log(floor / q[j]) / lb if q[j] > 0 else math.inf
        fail_gap = math.log(gap / ratio[j]) / lb if math.isfinite(ratio[j]) else -math.inf
        margins.append(max(fail_floor, fail_gap))
        if q[j] < floor / band:
            break  # every later bar is smaller still: its floor test fails by more than a band
    return k, min(margins) - 1.0 if margins else math.inf


def floor_fraction(scale: float, params: TopologyParams = TOPOLOGY, boundary: bool = False) -> float:
    """The feature floor of a component of filtration end ``scale`` (s), as a fraction of it:
    ``min_persistence_fraction``, or for an interior estimate (not ``boundary``) ``max_floor / scale`` when
    that is smaller (``max_floor`` set).  Only the interior: the resolution datasheet that gives the cap its
    meaning (holes resolved at the reference threshold) measured random walks, not wall traces."""
    f = params.min_persistence_fraction
    return f if params.max_floor is None or boundary or scale <= 0 else min(f, params.max_floor / scale)


def _doubted(sig: Significance, reason: str, betti: tuple[int, int] | None = None) -> Significance:
    """``sig`` undetermined for one more ``reason`` (confidence at most 0.49), with ``betti`` if given."""
    return Significance(sig.betti if betti is None else betti, UNDETERMINED, min(sig.confidence, 0.49),
                        sig.reasons + [reason], sig.margin)


def _confidence(margin: float) -> float:
    return 1.0 if math.isinf(margin) and margin > 0 else float(min(1.0, max(0.0, 0.5 + margin / 2)))


def judge(components: list[ComponentBars], n_events: int, n_landmarks: int,
          params: TopologyParams = TOPOLOGY, boundary: bool = False) -> Significance:
    """Count features, give the verdict and the confidence (see the module docstring).

    Args:
        components: one :class:`ComponentBars` per component of the landmark complex.
        n_events: events kept in the window (after the component filter).
        n_landmarks: landmarks of the complex.
        boundary: the swarm maps the boundary (wall following): what it maps
            is a union of closed curves, so each component counts at most one
            loop (more are artifacts of the metric where two walls run close,
            e.g. D3's outer wall pinched at its passage) and fewer loops than
            components is undetermined (:func:`check_boundary`).
    """
    if not components:
        return Significance((0, 0), UNDETERMINED, 0.0, [REASON_NO_COMPLEX])
    b0 = b1 = 0
    margin = math.inf
    for c in components:
        if c.scale <= 0:  # a single landmark: one component, no bars
            b0 += 1
            continue
        args = (floor_fraction(c.scale, params, boundary), params.feature_gap, params.ambiguity_band)
        k0, m0 = gap_cut(np.asarray(c.h0) / c.scale, *args)
        k1, m1 = gap_cut(np.asarray(c.h1) / c.scale, *args)
        if boundary and k1 > 1:
            k1, m1 = 1, math.inf  # a closed curve has one loop: the cut below the longest bar does not matter
        b0 += 1 + k0
        b1 += k1
        margin = min(margin, m0, m1)
    confidence = _confidence(margin)
    reasons = [REASON_AMBIGUOUS] if margin < 0 else []
    if n_events < params.min_events or n_events < params.min_events_per_landmark * max(1, n_landmarks):
        reasons.append(REASON_FEW_EVENTS)
        confidence = min(confidence, params.low_data_confidence)
    if reasons:
        confidence = min(confidence, 0.49)
    sig = Significance((b0, b1), UNDETERMINED if reasons else CONFIDENT, confidence, reasons, margin)
    return check_boundary(sig) if boundary else sig


def confirm(primary: Significance, previous: Significance | None, growth: bool = False,
            merged: bool = False) -> Significance:
    """The primary estimate, undetermined unless the disjoint previous window gives the same Betti numbers.

    ``previous`` None means there was no room for a second window.  The
    confidence is the smaller of the two (the previous window must be clear too).
    ``growth`` (wall following with ``TopologyParams.confirm_boundary_growth``): a confident previous
    window with no more components and no more loops than the primary also confirms it.  Walls do not go
    away, and a wall-following swarm's trace only grows: the earlier window's closed circles are among the
    later one's, and what it lacks is a wall its agent chains had not yet closed round.
    ``merged`` (the interior with ``TopologyParams.confirm_merged_components``): a previous window with
    the same loops and more components also confirms it, and its sub-swarm doubt
    (:data:`REASON_SOCIAL`) does not carry over.  The encounter complex cannot join two physical
    components (their agents never meet), so the components the primary lacks were sub-swarms that
    mixed since; the primary's loops recur, which is what confirmation tests (noise loops do not).
    """
    if previous is None:
        return _doubted(primary, REASON_NO_SECOND)
    reasons = list(primary.reasons)
    conf = min(primary.confidence, previous.confidence)
    grown = (growth and previous.verdict == CONFIDENT and previous.betti[0] <= primary.betti[0]
             and previous.betti[1] <= primary.betti[1])
    mixed = merged and previous.betti[1] == primary.betti[1] and previous.betti[0] > primary.betti[0]
    if tuple(previous.betti) != tuple(primary.betti) and not (grown or mixed):
        reasons.append(REASON_UNCONFIRMED)
    elif previous.verdict != CONFIDENT:
        reasons.extend(r for r in previous.reasons if r not in reasons and not (mixed and r == REASON_SOCIAL))
    if reasons:
        conf = min(conf, 0.49)
    return Significance(primary.betti, UNDETERMINED if reasons else CONFIDENT, conf, reasons,
                        min(primary.margin, previous.margin))


def grown_trace(betti: tuple[int, int] | list[int], previous_betti: tuple[int, int] | list[int] | None,
                verdict: str | None) -> bool:
    """Whether a confident estimate was confirmed only as a growing wall trace (:func:`confirm` with
    ``growth``): its confirming window had fewer components or loops than it has.

    Such an estimate says the boundary has *at least* these circles: the trace was still closing rings
    when the window ended, so it is a lower bound on the walls, not a count of them (generator arena
    5082, docs/accuracy.md "Session 15": a grown (2, 2) taken as the whole boundary of a room with a
    third ring not yet closed).  Every other confident estimate had a confirming window with its own
    Betti numbers.
    """
    return (verdict == CONFIDENT and previous_betti is not None
            and tuple(int(b) for b in previous_betti) != tuple(int(b) for b in betti))


def check_boundary(sig: Significance) -> Significance:
    """Under wall following: undetermined unless every component has a loop (beta_1 >= beta_0).

    What WF maps is the boundary of a bounded planar region, a union of
    closed curves: each component of a complete map is a circle.  A component
    without its loop is a wall the agent chains have not yet closed round
    (seen as a confident (1, 0) on D3 in phase II of Table II, whose outer
    wall the swarm had walked).  No parameter.
    """
    if sig.betti[1] >= sig.betti[0]:
        return sig
    return _doubted(sig, REASON_OPEN_BOUNDARY)


def known_components(components: list[ComponentBars]) -> list[ComponentBars]:
    """The bars to judge when the free space's components are known (one group of agents, one component
    of the landmark complex): the H1 bars alone, each component keeping its scale.  Agents that met share
    a component of free space, so no finite H0 bar can be a second one; a long one is a bottleneck of the
    encounter metric (``TopologyParams.components_from_agent_groups``)."""
    return [ComponentBars(h1=c.h1, h0=np.zeros(0), scale=c.scale) for c in components]


def check_components(sig: Significance, groups: int, pieces: int | None = None) -> Significance:
    """Interior (RW / NM): undetermined when beta_0 exceeds ``groups``, the groups of agents whose
    encounters do not join them (:func:`~.agent_groups.agent_groups` over the estimate's span).

    Agents that met, directly or through others, are in one component of the free space, so more
    components than groups are sub-swarms that have not mixed inside the window: a gap in the
    encounter metric, not a wall.  Issue 20 saw a confident (2, 0) at t = 60 s in a 1 m square with
    one round hole (510 agents, clustered start, RW); on 40 held-out runs of that room every estimate
    with beta_0 > 1 had a single agent group over its 20 s span (docs/accuracy.md).  No parameter.

    ``pieces`` (``TopologyParams.join_met_pieces``): the components of the landmark complex.  When every
    component the estimate counts is such a piece (beta_0 = ``pieces``: no finite H0 bar is a feature),
    the pieces are sub-swarms of ``groups`` components of the free space, and each piece's loops are
    loops of the free space: the estimate is (``groups``, beta_1) and keeps its verdict.  The pieces'
    regions are disjoint, so their holes add up, but a hole between two pieces is seen by neither: the
    pieces are a lower bound on the holes, and pieces with no loop at all deny none
    (:data:`REASON_PIECES_NO_LOOP`, undetermined).
    """
    if sig.betti[0] <= max(groups, 1):
        return sig
    if pieces is not None and groups >= 1 and sig.betti[0] == pieces:
        if sig.betti[1] == 0:
            return _doubted(sig, REASON_PIECES_NO_LOOP, (int(groups), 0))
        return Significance((int(groups), sig.betti[1]), sig.verdict, sig.confidence, list(sig.reasons), sig.margin)
    return _doubted(sig, REASON_SOCIAL)


def check_spread(sig: Significance, dispersion: float, limit: float | None) -> Significance:
    """Interior: undetermined when the agents' encounter counts have a variance more than ``limit`` times
    their mean (:func:`~.spread.encounter_dispersion`; ``TopologyParams.max_encounter_dispersion``, None:
    no check): a swarm denser on one side of what it explored resolves the holes of the sparse side
    worse than the estimate's threshold says (:data:`REASON_UNEVEN`).  nan (too few agents) passes."""
    if limit is None or not dispersion > limit:
        return sig
    return _doubted(sig, REASON_UNEVEN)


def _votes(sigs: list[Significance]) -> dict[tuple[int, int], list[int]]:
    """Betti numbers -> indices of the subsamples that vote for them (only the ambiguity band may doubt a vote)."""
    out: dict[tuple[int, int], list[int]] = {}
    for i, s in enumerate(sigs):
        if all(r == REASON_AMBIGUOUS for r in s.reasons):
            out.setdefault(tuple(s.betti), []).append(i)  # type: ignore[arg-type]
    return out


def quorum(k: int, need: int | None = None) -> int:
    """Votes a window needs of ``k`` subsamples: ``need``, or a majority (k // 2 + 1) when None;
    ``ValueError`` unless 1 <= need <= k.  Below a majority two answers could both reach it: the
    subsamples are computed in seed order and stop at the first answer that does."""
    if k < 1:
        raise ValueError(f"subsamples must be >= 1, got {k}")
    q = k // 2 + 1 if need is None else int(need)
    if not 1 <= q <= k:
        raise ValueError(f"subsample_quorum must be between 1 and subsamples ({k}), got {need}")
    return q


def vote_decided(sigs: list[Significance], k: int, need: int | None = None) -> bool:
    """Whether the first ``len(sigs)`` of ``k`` subsamples already decide :func:`vote` (the rest cannot change it)."""
    need, left = quorum(k, need), k - len(sigs)
    best = max((len(v) for v in _votes(sigs).values()), default=0)
    return len(sigs) >= k or best >= need or best + left < need


def vote(sigs: list[Significance], k: int, need: int | None = None) -> tuple[int, Significance]:
    """The window's judgment from its subsamples' (at least the first ones that decide it, of ``k``).

    Returns (index of the subsample whose estimate carries the result, the window's
    :class:`Significance`): confident with the Betti numbers of at least :func:`quorum` voting
    subsamples (the earliest such subsample carries it), confidence = the agreeing fraction of ``k``;
    otherwise undetermined with the most-voted Betti numbers (the first subsample's if none votes), the
    non-voting subsamples' reasons and :data:`REASON_SPLIT_VOTE`.  One subsample is returned as it is.
    """
    if not sigs:
        raise ValueError("vote needs at least one subsample")
    need = quorum(k, need)
    if k == 1:
        return 0, sigs[0]
    votes = _votes(sigs)
    top = max(votes.values(), key=lambda v: (len(v), -v[0]), default=[])
    if len(top) >= need:
        w = sigs[top[0]]
        return top[0], Significance(w.betti, CONFIDENT, len(top) / k, [], w.margin)
    i = top[0] if top else 0
    reasons = [r for s in sigs for r in s.reasons if r != REASON_AMBIGUOUS]
    reasons = list(dict.fromkeys(reasons + [REASON_SPLIT_VOTE]))
    return i, Significance(sigs[i].betti, UNDETERMINED, min(len(top) / k, 0.49), reasons, sigs[i].margin)
