"""The objective as one Objective (named terms, their scale, OP), held by the scenario; checked
against Eq. 7 written out in numpy and against the metrics computed independently."""

from __future__ import annotations

import numpy as np
import pytest

import opah
from opah.curve.smoothness import batch_smoothness
from opah.engine.bound import OpBound, op_lower_bound
from opah.engine.spec import SweepSpec
from opah.objectives import (
    KNOWN_TERMS,
    TERMS,
    WEIGHT_NAMES,
    Objective,
    Term,
    op_value,
)
from opah.paper.examples import paper


def _metrics(n=50, seed=3):
    sc = paper(1)
    p = sc.polygons()[3]
    shapes = np.random.default_rng(seed).uniform(0.0, 1.0, (n, 3))
    met = dict(opah.batch_metrics(p, shapes, domain="any"))
    met.update(batch_smoothness(p, shapes, domain="any"))
    return sc, p, shapes, met


def test_the_scenario_holds_the_objective_of_its_weights_and_chord():
    sc = paper(1).replace(weights=(0.1, 0.2, 0.3, 0.4))
    obj = sc.objective
    assert obj == Objective(dict(zip(TERMS, (0.1, 0.2, 0.3, 0.4), strict=True)), sc.chord)
    assert obj.names == WEIGHT_NAMES == (*TERMS, "arc_jerk", "max_curvature")
    assert [t.metric for t in obj.terms] == [
        "jerk_energy",
        "curvature_energy",
        "distance_objective",
        "length",
        "arc_jerk",
        "max_curvature",
    ]
    D = sc.chord
    # Each term over D to the power of its length dimension.
    np.testing.assert_array_equal(obj.scale, [D**-2, D**2, 1 / D, 1 / D, D**3, D])
    np.testing.assert_array_equal(sc.replace(normalize="none").objective.scale, np.ones(6))
    # The paper's weights need only the paper's metrics; a geometric term adds its source.
    assert obj.columns == opah.METRICS
    smooth = paper(1, weights={"length": 0.5, "max_curvature": 0.5}).objective
    assert smooth.columns == (*opah.METRICS, "arc_jerk", "max_curvature")
    assert smooth.record() == dict.fromkeys(WEIGHT_NAMES, 0.0) | {
        "length": 0.5,
        "max_curvature": 0.5,
    }
    assert obj.record() == [0.1, 0.2, 0.3, 0.4]


@pytest.mark.parametrize("normalize", ["chord", "none"])
def test_op_is_the_weighted_sum_of_the_scaled_terms(normalize):
    sc, p, shapes, met = _metrics()
    w = {"jerk": 0.1, "curvature": 0.2, "distance": 0.1, "length": 0.3}
    w |= {"arc_jerk": 0.2, "max_curvature": 0.1}
    sc = sc.replace(weights=w, normalize=normalize)
    D = sc.chord if normalize == "chord" else 1.0
    # Eq. 7 written out term by term, plus the two geometric terms (J·D³, max κ·D).
    want = (
        0.1 * met["jerk_energy"] / D**2
        + 0.2 * met["curvature_energy"] * D**2
        + 0.1 * met["distance_objective"] / D
        + 0.3 * met["length"] / D
        + 0.2 * met["arc_jerk"] * D**3
        + 0.1 * met["max_curvature"] * D
    )
    got = sc.objective.op(met)
    np.testing.assert_allclose(got, want, rtol=1e-13)
    # The function of the old signature is the same objective, bit for bit.
    np.testing.assert_array_equal(
        got, op_value(met, sc.weights, sc.chord, normalize, sc.smoothness_weights)
    )
    # Without the geometric columns, given the curves, the objective computes them.
    paper_only = opah.batch_metrics(p, shapes, domain="any")
    np.testing.assert_array_equal(sc.objective.op(paper_only, p, shapes), got)
    one = {k: float(v[0]) for k, v in met.items()}
    assert isinstance(sc.objective.op(one), float)
    assert sc.objective.op(one) == pytest.approx(got[0], rel=4e-16, abs=0)
    # A curve's own metrics, as Curve.metrics gives them, and the lazy geometric columns.
    c = opah.Curve(p, shapes[0], domain="any")
    assert sc.objective.op(c.metrics(), p, shapes[0]) == pytest.approx(got[0], rel=1e-12)


def test_weights_by_name_leave_the_missing_terms_out_and_bad_names_are_named():
    _, _, _, met = _metrics()
    by_name = Objective({"length": 1.0}, 2.0)
    assert by_name.weights == (0.0, 0.0, 0.0, 1.0, 0.0, 0.0)
    np.testing.assert_array_equal(by_name.op(met), met["length"] / 2.0)
    with pytest.raises(opah.OpahError, match="no term named 'lenght'"):
        Objective({"lenght": 1.0}, 2.0)
    with pytest.raises(opah.OpahError, match="expected 6 numbers"):
        Objective((0.5, 0.5), 2.0)
    with pytest.raises(opah.OpahError, match="normalize"):
        Objective({}, 2.0, "unit")


def test_an_unweighted_geometric_term_does_not_enter_op_even_at_a_cusp():
    # λ3 = 3 stops the curve at its end: arc_jerk and max κ are +inf there (a cusp). With
    # their weights 0 the paper's OP stays finite, and equal to Eq. 7.
    sc = paper(1)
    p = sc.polygons()[0]
    shapes = np.array([[0.0, 0.0, 3.0]])
    met = dict(opah.batch_metrics(p, shapes, domain="any"))
    met.update(batch_smoothness(p, shapes, domain="any"))
    assert met["arc_jerk"][0] == np.inf
    op = sc.objective.op(met)
    assert np.isfinite(op[0]) and op[0] == op_value(met, sc.weights, sc.chord)[0]
    inf = paper(1, weights={"length": 0.5, "max_curvature": 0.5}).objective.op(met)
    assert inf[0] == np.inf


def test_a_term_of_its_own_enters_the_objective_by_name():
    _, _, _, met = _metrics()
    mean_k = Term("mean_curvature", "mean_curvature", -1)
    obj = Objective({"length": 0.5, "mean_curvature": 0.5}, 3.0, terms=(*KNOWN_TERMS, mean_k))
    want = 0.5 * met["length"] / 3.0 + 0.5 * met["mean_curvature"] * 3.0
    np.testing.assert_allclose(obj.op(met), want, rtol=1e-14)
    assert obj.columns == opah.METRICS  # its column comes with the paper's metrics
    with pytest.raises(opah.OpahError, match="metric source 'nowhere'"):
        Objective({}, 3.0, terms=(Term("x", "x", 0, "nowhere"),))


def test_the_op_bound_reads_the_objective_and_stays_below_op():
    sc, p, shapes, met = _metrics(n=200)
    for weights in (None, {"jerk": 0.3, "distance": 0.2, "arc_jerk": 0.3, "max_curvature": 0.2}):
        for norm in ("chord", "none"):
            s = (
                sc.replace(normalize=norm)
                if weights is None
                else sc.replace(weights=weights, normalize=norm)
            )
            obj = s.objective
            bound = OpBound.for_objective(p, obj)
            assert bound is not None
            low, op = bound(shapes), obj.op(met)
            np.testing.assert_array_equal(low, op_lower_bound(p, shapes, *obj.part(TERMS)))
            assert np.all(low <= op)
            if weights is None:  # the paper's OP: a bound that means something
                assert np.all(low > 0.5 * op)
    # A weighted term that may be negative: no bound, and the sweep prunes nothing.
    signed = Term("minus_length", "length", 1, nonnegative=False)
    obj = Objective({"jerk": 0.5, "minus_length": 0.5}, 3.0, terms=(*KNOWN_TERMS, signed))
    assert OpBound.for_objective(p, obj) is None
    spec = SweepSpec(sc, None)  # type: ignore[arg-type]
    assert all(spec.polygon_bound(k) is not None for k in range(spec.n_polygons))


def test_a_result_that_weighs_a_geometric_term_reads_back(tmp_path):
    # Its stored OP includes the geometric term; the reader checks it with the same objective.
    sc = paper(1, weights={"length": 0.5, "arc_jerk": 0.5})
    r = opah.plan(sc, samples=300)
    assert r.ok
    back = opah.PlanResult.from_json(r.to_json(tmp_path / "result.json"))
    assert back.pair.op == r.pair.op
    assert back.pair.op == pytest.approx(sc.objective.op(r.best.metrics(), *_curve(r.best)))


def _curve(c):
    return c.control_points, c.shape


def test_op_sums_in_the_orders_earlier_versions_rounded_in():
    # A batch's rows: two lanes, (O_J + O_d) + (O_κ + O_L), as the matrix product of many
    # rows rounded; one curve's terms in order, as a one-row product did. Both orders are
    # fixed per row, so a row's OP does not depend on the rows sharing its call.
    sc, _, _, met = _metrics()
    sc = sc.replace(weights=[0.3, 0.2, 0.15, 0.35])
    D, w = sc.chord, np.array(sc.weights)
    t = np.stack(
        [
            met["jerk_energy"] * D**-2,
            met["curvature_energy"] * D**2,
            met["distance_objective"] * (1.0 / D),
            met["length"] * (1.0 / D),
        ],
        axis=1,
    )
    t = t * w
    got = sc.objective.op(met)
    np.testing.assert_array_equal(got, (t[:, 0] + t[:, 2]) + (t[:, 1] + t[:, 3]))
    for k in (0, 1, len(got) - 1):
        np.testing.assert_array_equal(
            sc.objective.op({n: v[k : k + 1] for n, v in met.items()}), got[k : k + 1]
        )
        one = sc.objective.op({n: float(v[k]) for n, v in met.items()})
        assert one == ((t[k, 0] + t[k, 1]) + t[k, 2]) + t[k, 3]


@pytest.mark.parametrize(
    "weights",
    [[0.3, 0.2, 0.15, 0.35], {"jerk": 0.2, "length": 0.5, "arc_jerk": 0.2, "max_curvature": 0.1}],
)
@pytest.mark.parametrize("normalize", ["chord", "none"])
def test_op_each_row_is_the_one_curve_op(weights, normalize):
    # The CBC table's OP: many curves at once, each with the bits of the one-curve sum (which
    # differs from a batch's two-lane sum in the last bit for some rows).
    sc, _, _, met = _metrics(200)
    obj = sc.replace(weights=weights, normalize=normalize).objective
    got = obj.op_each(met)
    want = np.array([obj.op({n: float(v[k]) for n, v in met.items()}) for k in range(200)])
    np.testing.assert_array_equal(got.view(np.int64), want.view(np.int64))
