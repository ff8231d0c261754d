"""The λ refinement's record against independent values: OP from the numpy reference curve,
clearance from a dense numpy distance and the certified margin test, the λ box kept open, and
a scenario whose objective weighs a term beyond the paper's (which needs the curve itself)."""

from __future__ import annotations

import numpy as np
import pytest

import opah
from opah.curve.reference import ReferenceCurve
from opah.curve.smoothness import batch_smoothness
from opah.paper.examples import paper
from opah.planning.refine import refine


def _reference_op(curve, sc) -> float:
    """Eq. 7, chord-normalised, from the numpy reference metrics; the arc-length jerk (a term
    beyond the paper) from opah.batch_smoothness, dimension −3 (× D³)."""
    m = ReferenceCurve(curve.control_points, curve.shape).metrics()
    d = float(np.linalg.norm(sc.goal - sc.start))
    terms = {
        "jerk": m["jerk_energy"] / d**2,
        "curvature": m["curvature_energy"] * d**2,
        "distance": m["distance_objective"] / d,
        "length": m["length"] / d,
    }
    op = sum(sc.objective.weight(k) * v for k, v in terms.items())
    w = sc.objective.weight("arc_jerk")
    if w:
        s = batch_smoothness(curve.control_points, np.array([curve.shape]), domain="any")
        op += w * float(s["arc_jerk"][0]) * d**3
    return float(op)


def _distance(curve, points) -> float:
    t = np.linspace(0.0, 1.0, 20001)
    return float(np.linalg.norm(curve.evaluate(t)[:, None] - points[None], axis=2).min())


@pytest.mark.parametrize(
    "weights",
    [(0.25, 0.25, 0.25, 0.25), {"jerk": 0.4, "length": 0.3, "arc_jerk": 0.3}],
    ids=["paper", "arc_jerk"],
)
def test_the_refinement_improves_on_the_sample_and_every_number_checks_out(weights):
    sc = paper(1, weights=weights)
    r = opah.plan(sc, samples=300, seed=2)
    start = r.best
    ref = refine(r.scenario, start)
    sc = r.scenario
    # The sample's and the classical curve's numbers.
    assert ref.sample_shape == list(start.shape)
    assert ref.sample_op == pytest.approx(_reference_op(start, sc), rel=1e-7)
    assert ref.sample_length == pytest.approx(start.length(), rel=1e-12)
    cbc = opah.Curve(start.control_points, (0.0, 0.0, 0.0))
    assert ref.cbc_op == pytest.approx(_reference_op(cbc, sc), rel=1e-7)
    assert ref.cbc_length == pytest.approx(cbc.length(), rel=1e-12)
    # The paper's sweep leaves room: SLSQP finds a lower OP that is certified clear.
    assert ref.improved and ref.iterations >= 1
    assert ref.op < ref.sample_op
    curve = ref.curve
    assert list(curve.shape) == ref.shape
    np.testing.assert_array_equal(curve.control_points, start.control_points)
    assert ref.op == pytest.approx(_reference_op(curve, sc), rel=1e-7)
    assert ref.length == pytest.approx(curve.length(), rel=1e-12)
    # Strictly inside the (open) λ box.
    lo, hi = np.asarray(sc.shape_box.low), np.asarray(sc.shape_box.high)
    assert np.all(np.asarray(ref.shape) > lo) and np.all(np.asarray(ref.shape) < hi)
    # Clear by the certified test at the margin, and by a dense numpy distance.
    pts = sc.waypoints
    assert opah.check_obstacles(
        curve.control_points, [ref.shape], sc.obstacles, sc.margin, domain="any"
    )[0]
    assert _distance(curve, pts) >= sc.margin
    assert ref.clearance == pytest.approx(_distance(curve, pts), abs=1e-6)


def test_a_lower_op_that_is_not_certified_clear_keeps_the_sample(caplog):
    # Example 1's best sample refined under a margin of 1.8, more than it has (1.79), for one
    # SLSQP iteration: it ends at a lower OP whose curve is not yet clear (the log says so),
    # and the record keeps the sample: an uncertified curve is never reported. (Three
    # iterations reach a certified clear curve of lower OP.)
    r = opah.plan(paper(1), samples=300, seed=2)
    sc = r.scenario.replace(margin=1.8)
    with caplog.at_level("INFO", logger="opah.planning.refine"):
        ref = refine(sc, r.best, maxiter=1)
    (line,) = [m for m in caplog.messages if m.startswith("refine: SLSQP")]
    before, after = (float(x) for x in line.split("OP ")[1].split(" (")[0].split(" -> "))
    assert after < before and line.endswith("(not certified clear)")
    assert line.startswith("refine: SLSQP kept the sample after 1 iterations: OP ")
    assert not ref.improved
    assert ref.shape == ref.sample_shape == list(r.best.shape)
    assert ref.op == ref.sample_op == pytest.approx(_reference_op(r.best, sc), rel=1e-7)
    assert ref.curve is r.best


def test_a_refinement_that_reaches_the_box_stays_inside_the_open_box():
    # Example 2's refined λ2 ends on the sampling box's lower end, which the paper's box
    # leaves open: it must stay strictly inside, a hair (1e-9 × the span) from it, and OP
    # must really fall towards that end there (a numpy central difference of the reference
    # OP: the bound is active, not an accident of where SLSQP stopped).
    r = opah.plan(paper(2), samples=500)
    sc = r.scenario
    ref = refine(sc, r.best)
    assert ref.improved
    lo, hi = np.asarray(sc.shape_box.low), np.asarray(sc.shape_box.high)
    lam = np.asarray(ref.shape)
    assert np.all(lam > lo) and np.all(lam < hi)
    hair = 1e-9 * (hi - lo)
    at_low = np.abs(lam - lo) <= 2 * hair
    assert at_low.tolist() == [False, True, False]
    cp = ref.curve.control_points
    h = 1e-4
    step = np.array([0.0, h, 0.0])
    up = _reference_op(opah.Curve(cp, tuple(lam + step), domain="any"), sc)
    down = _reference_op(opah.Curve(cp, tuple(lam - step), domain="any"), sc)
    assert (up - down) / (2 * h) > 1e-3  # 2.0e-3 (OP differences ~4e-7, exact to ~1e-12)
    opah.Curve(cp, ref.shape)  # a curve of the default (open) domain


def _op_gradient(lam, cp, sc, h=1e-5) -> np.ndarray:
    """Central differences of the numpy reference OP (OP ~4.5, exact to ~1e-12: the
    gradient to ~1e-7)."""
    g = []
    for e in np.eye(3):
        up = _reference_op(opah.Curve(cp, tuple(lam + h * e), domain="any"), sc)
        down = _reference_op(opah.Curve(cp, tuple(lam - h * e), domain="any"), sc)
        g.append((up - down) / (2 * h))
    return np.array(g)


def test_a_refinement_on_two_faces_of_a_small_box_is_the_boxs_own_optimum(caplog):
    # Example 1's polygon with a λ box that cuts the unconstrained optimum (-1.736, 1.815,
    # 0.741) off on two sides: λ1 below its low end (a box of negative λ1, lo + hi < 0) and λ2
    # above its high end. The refined λ must end a hair inside both ends (never on or past
    # them) and be the box problem's KKT point by the numpy reference OP: OP rising into the
    # box at λ1's end and falling towards λ2's (so the bounds are active), and stationary in
    # λ3, which is free (0.084 at the unconstrained optimum's λ3, where a refinement without
    # the box and then clipped into it would end).
    r = opah.plan(paper(1), samples=500)
    cp = r.best.control_points
    sc = r.scenario.replace(shape_box=[[-1.70, 1.0, -1.0], [-1.0, 1.78, 3.0]])
    start = opah.Curve(cp, (-1.3, 1.5, 0.5), domain="any")
    with caplog.at_level("INFO", logger="opah.planning.refine"):
        ref = refine(sc, start)
    assert ref.improved and ref.message == "Optimization terminated successfully"
    (line,) = [m for m in caplog.messages if m.startswith("refine: SLSQP")]
    assert line == (
        f"refine: SLSQP improved after {ref.iterations} iterations: OP {ref.sample_op:.9g} -> "
        f"{ref.op:.9g} (certified clear)"
    )
    lo, hi = np.asarray(sc.shape_box.low), np.asarray(sc.shape_box.high)
    lam = np.asarray(ref.shape)
    assert np.all(lam > lo) and np.all(lam < hi)
    hair = 1e-9 * (hi - lo)
    assert lam[0] - lo[0] <= 2 * hair[0] and hi[1] - lam[1] <= 2 * hair[1]
    assert 0.1 < (lam[2] - lo[2]) / (hi[2] - lo[2]) < 0.9
    g = _op_gradient(lam, cp, sc)
    assert g[0] > 0.1 and g[1] < -5e-4 and abs(g[2]) < 1e-4, g  # 0.535, -1.1e-3, 6.5e-7
    # The clearance constraint is far from binding: the box alone decides.
    assert _distance(ref.curve, sc.waypoints) > sc.margin + 0.5


def test_a_refined_curve_is_kept_only_when_the_margin_test_certifies_it(monkeypatch):
    # SLSQP stopping short of its constraint, on purpose: it "returns" a λ of lower OP whose
    # full certified clearance (an upper value, within the tolerance above the truth) is
    # exactly the margin. The margin test cannot certify that curve (its lower bound is
    # below the margin), and neither can a dense numpy distance with a Lipschitz allowance,
    # so the sample is kept; checking the full clearance against the margin would keep it.
    from scipy.optimize import OptimizeResult

    from opah.planning import refine as refine_module

    r = opah.plan(paper(1), samples=300, seed=2)
    sc = r.scenario
    cp = r.best.control_points
    lam = np.asarray(refine(sc, r.best).shape)
    full = opah.clearance(opah.Curve(cp, tuple(lam), domain="any"), sc.obstacles)
    sc = sc.replace(margin=full.distance)
    assert full.lower_bound < full.distance  # a curve point attains it; the bound is below
    monkeypatch.setattr(
        refine_module,
        "minimize",
        lambda *a, **k: OptimizeResult(x=lam.copy(), nit=1, message="stopped short"),
    )
    ref = refine(sc, r.best)
    assert not ref.improved and ref.shape == list(r.best.shape)
    curve = opah.Curve(cp, tuple(lam), domain="any")
    ok = opah.check_obstacles(cp, [lam], sc.obstacles, sc.margin, domain="any")[0]
    assert not ok
    # Dense numpy distance (an upper value) at the margin to 1e-6 (samples 5e-5 apart at a
    # speed of ~30 miss the closest point by ≤ 7.5e-4, so by ~(7.5e-4)²/(2·1.7) = 1.7e-7 in
    # distance), and its lower bound min − max|r'|·Δt/2 below it: no independent proof of
    # clearance either.
    t = np.linspace(0.0, 1.0, 20001)
    dense = _distance(curve, sc.waypoints)
    speed = np.linalg.norm(curve.derivative(t, 1), axis=1).max()
    assert abs(dense - sc.margin) <= 1e-6
    assert dense - 1.01 * speed * (t[1] - t[0]) / 2 < sc.margin


def test_a_box_beyond_the_default_domain_is_refined_inside_it():
    # λ2 ∈ (2.05, 2.8): every curve of this box is outside the default "nonnegative" domain
    # (λ2 ≤ 2), so the refinement works in "any". OP falls towards λ2's low end (the free
    # optimum's λ2 is 1.81), where the refined λ2 ends a hair inside; its OP is the numpy
    # reference's (8.01 from the start's 9.12).
    r = opah.plan(paper(1), samples=300, seed=2)
    cp = r.best.control_points
    sc = r.scenario.replace(shape_box=[[-2.0, 2.05, -1.0], [1.0, 2.8, 3.0]])
    start = opah.Curve(cp, (-1.7, 2.3, 0.7), domain="any")
    ref = refine(sc, start)
    assert ref.improved and ref.op < ref.sample_op
    lam = np.asarray(ref.shape)
    assert 0.0 < lam[1] - 2.05 <= 2 * 1e-9 * 0.75
    assert ref.op == pytest.approx(_reference_op(ref.curve, sc), rel=1e-7)
    assert ref.sample_op == pytest.approx(_reference_op(start, sc), rel=1e-7)
