"""The OP lower bound that prunes the sweep (opah.engine.bound) never exceeds a curve's OP,
over polygons of every size, both normalisations and any weights; and pruning with it
changes no plan."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given
from hypothesis import strategies as st

import opah
from opah.engine import bound as B
from opah.engine.bound import op_lower_bound
from opah.objectives import TERMS, Objective, op_value
from opah.paper.examples import paper

ONE_HOT = [tuple(float(i == k) for i in range(4)) for k in range(4)]


def _scale(chord, normalize):
    """(4,) the objective's normalisation factors of the paper's terms (the weights do not
    enter them)."""
    return Objective({}, chord, normalize).part(TERMS)[1]


def _polygon(rng: np.random.Generator, chord: float) -> np.ndarray:
    """A random polygon with ||P3 − P0|| = chord, inner points within a few chords; now and
    then collinear (the straight curves, where the distance and length bounds are tight)."""
    p0 = rng.normal(size=3) * chord * rng.uniform(0, 5)
    u = rng.normal(size=3)
    u /= np.linalg.norm(u)
    p3 = p0 + chord * u
    if rng.uniform() < 0.25:
        a, b = np.sort(rng.uniform(0, 1, 2))
        inner = [p0 + a * chord * u, p0 + b * chord * u]
    else:
        inner = [p0 + chord * rng.normal(size=3) * rng.uniform(0.05, 3) for _ in range(2)]
    return np.array([p0, *inner, p3])


def _true_op(p, lam, weights, chord, normalize):
    met = opah.batch_metrics(p, lam, domain="any")
    return op_value(met, weights, chord, normalize)


weights_st = st.one_of(
    st.sampled_from(ONE_HOT),
    st.lists(st.floats(0.0, 1.0), min_size=4, max_size=4)
    .filter(lambda w: sum(w) > 1e-3)
    .map(lambda w: tuple(np.asarray(w) / sum(w))),
)


@given(
    log_chord=st.floats(-3.0, 3.0),
    normalize=st.sampled_from(["chord", "none"]),
    weights=weights_st,
    seed=st.integers(0, 2**32 - 1),
)
@example(log_chord=-3.0, normalize="chord", weights=ONE_HOT[3], seed=1)  # length, chord < 1
@example(log_chord=0.5, normalize="chord", weights=ONE_HOT[0], seed=2)  # jerk only: tight
@example(log_chord=2.0, normalize="none", weights=ONE_HOT[0], seed=3)
@example(log_chord=-2.0, normalize="none", weights=ONE_HOT[2], seed=4)
def test_the_bound_is_below_every_curves_op(log_chord, normalize, weights, seed):
    rng = np.random.default_rng(seed)
    chord = 10.0**log_chord
    p = _polygon(rng, chord)
    box = paper(1).shape_box
    lam = np.asarray(box.low) + rng.uniform(size=(200, 3)) * (
        np.asarray(box.high) - np.asarray(box.low)
    )
    lam[:4] = 0.0  # the classical curve, on a straight polygon a straight line
    lam[4:8] *= 1e-3
    chord_true = float(np.linalg.norm(p[3] - p[0]))
    lb = op_lower_bound(p, lam, weights, _scale(chord_true, normalize))
    op = _true_op(p, lam, weights, chord_true, normalize)
    assert np.all(np.isfinite(lb)) and np.all(lb <= op), (lb - op).max()


@pytest.mark.parametrize("normalize", ["chord", "none"])
def test_the_jerk_only_bound_is_the_jerk_less_its_rounding_allowance(normalize):
    # O_J is exact in the bound: with all weight on jerk the bound is OP × (1 − 1e-6), so any
    # loosening of the allowance (a factor above 1) would put it above the true OP.
    rng = np.random.default_rng(5)
    p = _polygon(rng, 7.0)
    lam = rng.uniform(-1, 1, (50, 3))
    chord = float(np.linalg.norm(p[3] - p[0]))
    lb = op_lower_bound(p, lam, ONE_HOT[0], _scale(chord, normalize))
    op = _true_op(p, lam, ONE_HOT[0], chord, normalize)
    np.testing.assert_allclose(lb / op, 1 - 1e-6, rtol=1e-9)


def test_the_length_bound_is_tight_on_a_straight_polygon():
    # P0..P3 evenly on a line, λ = 0: the curve is the segment, L = D exactly, so the bound
    # with all weight on length is 1 − 1e-6 of the OP at any chord (a 1/D² scale is not).
    for chord in (1e-3, 1.0, 1e3):
        p = np.outer(np.array([0.0, 1 / 3, 2 / 3, 1.0]) * chord, [0.6, 0.8, 0.0])
        lam = np.zeros((1, 3))
        for normalize in ("chord", "none"):
            lb = op_lower_bound(p, lam, ONE_HOT[3], _scale(chord, normalize))
            op = _true_op(p, lam, ONE_HOT[3], chord, normalize)
            np.testing.assert_allclose(lb / op, 1 - 1e-6, rtol=1e-9)


def _plan_dict(sc):
    d = opah.plan(sc, keep=30).to_dict()
    d.pop("timings")
    d.pop("settings")
    return d


@pytest.mark.parametrize("weights", [(0.25, 0.25, 0.25, 0.25), (0.7, 0.0, 0.1, 0.2)])
@pytest.mark.parametrize("normalize", ["chord", "none"])
def test_a_plan_without_pruning_is_the_pruned_plan(weights, normalize, monkeypatch):
    sc = paper(1, samples=3000, weights=weights, normalize=normalize)
    pruned = _plan_dict(sc)

    # A bound of −inf prunes nothing: every valid pair's metrics are computed.
    def no_bound(self, shapes):
        return np.full(len(shapes), -np.inf)

    monkeypatch.setattr(B.OpBound, "__call__", no_bound)
    assert _plan_dict(sc) == pruned


def test_the_distance_bound_is_tight_when_the_inner_points_are_the_ends():
    # P1 = P0 and P2 = P3: the classical curve runs along the chord, where
    # Σ_i ||r − P_i|| = 2 D = D + ||P2 − P1|| at every point, so the bound (chord + inner
    # term) is the OP itself less its allowance; a bound without the inner term is half.
    for chord in (1e-3, 7.0, 1e3):
        u = np.array([0.6, 0.8, 0.0]) * chord
        p = np.array([0 * u, 0 * u, u, u])
        lam = np.zeros((1, 3))
        for normalize in ("chord", "none"):
            lb = op_lower_bound(p, lam, ONE_HOT[2], _scale(chord, normalize))
            op = _true_op(p, lam, ONE_HOT[2], chord, normalize)
            np.testing.assert_allclose(lb / op, 1 - 1e-6, rtol=1e-9)


@given(
    log_chords=st.lists(st.floats(-3.0, 3.0), min_size=1, max_size=4),
    normalize=st.sampled_from(["chord", "none"]),
    weights=weights_st,
    seed=st.integers(0, 2**32 - 1),
)
@example(log_chords=[-3.0, 3.0], normalize="chord", weights=ONE_HOT[3], seed=6)
@example(log_chords=[-1.0, 2.0, 0.0], normalize="none", weights=ONE_HOT[2], seed=7)
@example(log_chords=[1.5, -2.5], normalize="chord", weights=ONE_HOT[0], seed=8)
def test_the_batched_bound_is_each_polygons_own_and_below_every_op(
    log_chords, normalize, weights, seed
):
    # The batched sweep bounds the pairs of many polygons in one call: row s on polygon
    # index[s]. Each row is below the true OP of its curve, on its own polygon, and is the
    # one-polygon bound (its constants taken row-wise, equal to a few ulps), so it is as
    # tight as OpBound's: the rows interleave polygons of chords 1e-3..1e3.
    rng = np.random.default_rng(seed)
    polygons = np.array([_polygon(rng, 10.0**c) for c in log_chords])
    n = 40 * len(polygons)
    index = rng.integers(0, len(polygons), n)
    lam = rng.uniform(-0.5, 1.5, (n, 3))
    lam[:3] = 0.0
    # One objective scale for every row, as a sweep has: the first polygon's chord.
    chord0 = float(np.linalg.norm(polygons[0, 3] - polygons[0, 0]))
    scale = _scale(chord0, normalize)
    lb = B.op_lower_bound_rows(polygons, index, lam, weights, scale)
    assert lb.shape == (n,) and np.all(np.isfinite(lb))
    for k, p in enumerate(polygons):
        at = index == k
        if not at.any():
            continue
        own = op_lower_bound(p, lam[at], weights, scale)
        np.testing.assert_allclose(lb[at], own, rtol=1e-12, atol=0)
        met = opah.batch_metrics(p, lam[at], domain="any")
        op = Objective(dict(zip(TERMS, weights, strict=True)), chord0, normalize).op(met)
        assert np.all(lb[at] <= op), (lb[at] - op).max()


@pytest.mark.parametrize("term", range(4))
@pytest.mark.parametrize("normalize", ["chord", "none"])
def test_the_batched_bound_is_tight_where_the_single_one_is(term, normalize):
    # The straight polygon (length), the inner points at the ends (distance) and any polygon
    # with jerk only make the bound OP × (1 − 1e-6); curvature alone has the bound 0 (O_κ ≥ 0
    # is all it uses). Two polygons of chords 1e-3 and 1e3 in one call.
    rng = np.random.default_rng(9)
    out = []
    for chord in (1e-3, 1e3):
        u = np.array([0.6, 0.8, 0.0]) * chord
        if term == 2:
            p = np.array([0 * u, 0 * u, u, u])
        elif term == 3:
            p = np.outer([0.0, 1 / 3, 2 / 3, 1.0], u)
        else:
            p = _polygon(rng, chord)
        out.append(p)
    polygons = np.array(out)
    lam = np.zeros((4, 3)) if term != 0 else rng.uniform(-1, 1, (4, 3))
    index = np.array([0, 1, 1, 0])
    lb = B.op_lower_bound_rows(polygons, index, lam, ONE_HOT[term], np.ones(4))
    for s, k in enumerate(index):
        op = _true_op(polygons[k], lam[s : s + 1], ONE_HOT[term], 1.0, "none")[0]
        if term == 1:
            assert lb[s] == 0.0
        else:
            assert lb[s] / op == pytest.approx(1 - 1e-6, rel=1e-9)
    # With a scale, the same rows weigh each term by its factor (the sweep's normalisation).
    scale = _scale(7.0, normalize)
    scaled = B.op_lower_bound_rows(polygons, index, lam, ONE_HOT[term], scale)
    np.testing.assert_allclose(scaled, lb * scale[term], rtol=1e-12, atol=0)


def test_the_bounds_read_integer_polygons_and_indices_as_numbers():
    # The core's batch functions take float64 points and int64 indices only.
    p = np.array([[0, 0, 0], [1, 2, 0], [3, 1, 1], [4, 0, 0]])
    lam = np.array([[0.2, -0.1, 0.4], [0.0, 0.0, 0.0]])
    w, scale = (1, 0, 1, 1), _scale(4.0, "chord")
    want = op_lower_bound(p.astype(float), lam, w, scale)
    np.testing.assert_array_equal(op_lower_bound(p, lam, w, scale), want)
    rows = B.op_lower_bound_rows(p[None], np.array([0, 0], dtype=np.int32), lam, w, scale)
    np.testing.assert_allclose(rows, want, rtol=1e-15)


def test_an_objective_with_a_term_that_may_be_negative_has_no_bound():
    # A weighted term outside the paper's four counts as 0 in the bound, which only holds for
    # a term that is ≥ 0; with another, nothing is pruned (None), and with the paper's four
    # the bound is OpBound.of's.
    from opah.objectives import PAPER_TERMS, Term

    p = _polygon(np.random.default_rng(10), 3.0)
    signed = Term("signed", "length", 1, nonnegative=False)
    terms = (*PAPER_TERMS, signed)
    paper_only = Objective({"jerk": 0.5, "length": 0.5}, 3.0, terms=terms)
    with_signed = Objective({"jerk": 0.5, "signed": 0.5}, 3.0, terms=terms)
    unweighted = Objective({"jerk": 0.5, "length": 0.5, "signed": 0.0}, 3.0, terms=terms)
    assert B.OpBound.for_objective(p, with_signed) is None
    for obj in (paper_only, unweighted):
        b = B.OpBound.for_objective(p, obj)
        want = B.OpBound.of(p, *obj.part(TERMS))
        assert b is not None and (b.constant, b.jerk_weight) == (want.constant, want.jerk_weight)
