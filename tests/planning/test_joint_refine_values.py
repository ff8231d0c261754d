"""The joint refinement's numbers, each against a value computed apart (opah.planning.joint_refine).

* OP: Eq. 7 from the numpy reference metrics (opah.curve.reference) with O_d to the *chosen*
  polygon by scipy's adaptive quadrature, not opah's 256-point rule;
* the problem handed to SLSQP: bounds, scaling, start, options, as the module documents them;
* the certified margin test and the backtracking of ``_certified_step``, on stubs whose answer
  is known;
* the constraint's target: on a blocked chord the refined curve ends SAFETY × D inside the
  margin plus the tool radius.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate

import opah
from opah.curve.reference import ReferenceCurve
from opah.curve.smoothness import batch_smoothness
from opah.paper.examples import paper
from opah.planning import joint_refine
from opah.planning.joint_refine import BACKTRACK, SAFETY, refine_joint


def _blocked(tool_radius: float = 0.0):
    # Example 2 with a sphere on its chord: the optimum lies on the clearance constraint.
    sc0 = paper(2)
    mid = (sc0.start + sc0.goal) / 2
    sc = sc0.replace(obstacles=[*sc0.obstacles, opah.scene.Sphere(mid, 1.0)])
    if tool_radius:
        sc = sc.replace(tool_radius=tool_radius)
    return sc


@pytest.fixture(scope="module")
def blocked():
    sc = _blocked()
    r = opah.plan(sc, samples=500)
    return r.scenario, r.best


def _reference_op(curve, polygon, sc) -> float:
    """Eq. 7, chord-normalised, O_d to ``polygon`` (4, 3) by adaptive quadrature."""
    ref = ReferenceCurve(curve.control_points, curve.shape)
    m = ref.metrics()
    p = np.asarray(polygon, dtype=float)

    def od(u):
        r = ref.derivative(u, 0)[0]
        return float(np.linalg.norm(r - p, axis=1).sum())

    o_d = integrate.quad(od, 0.0, 1.0, epsabs=0.0, epsrel=1e-13, limit=200)[0]
    d = float(np.linalg.norm(sc.goal - sc.start))
    terms = {
        "jerk": m["jerk_energy"] / d**2,
        "curvature": m["curvature_energy"] * d**2,
        "distance": o_d / d,
        "length": m["length"] / d,
    }
    op = sum(sc.objective.weight(k) * v for k, v in terms.items())
    w = sc.objective.weight("arc_jerk")
    if w:  # beyond the paper: arc-length jerk, dimension −3 (× D³)
        s = batch_smoothness(curve.control_points, np.array([curve.shape]), domain="any")
        op += w * float(s["arc_jerk"][0]) * d**3
    return float(op)


@pytest.mark.parametrize(
    "weights", [None, {"jerk": 0.4, "length": 0.3, "arc_jerk": 0.3}], ids=["paper", "arc_jerk"]
)
def test_the_records_op_values_are_the_reference_ones(blocked, weights):
    sc, start = blocked
    if weights is not None:
        sc = sc.replace(weights=weights)
    ref = refine_joint(sc, start)
    assert ref.improved and ref.mode == "joint"
    p0 = start.control_points
    assert ref.op == pytest.approx(_reference_op(ref.curve, p0, sc), rel=1e-9)
    assert ref.sample_op == pytest.approx(_reference_op(start, p0, sc), rel=1e-9)
    cbc = opah.Curve(p0, (0.0, 0.0, 0.0))
    assert ref.cbc_op == pytest.approx(_reference_op(cbc, p0, sc), rel=1e-9)
    assert ref.cbc_length == pytest.approx(ReferenceCurve(p0, (0, 0, 0)).length(), rel=1e-12)
    assert ref.sample_shape == list(start.shape)
    assert ref.shape == list(ref.curve.shape)
    np.testing.assert_array_equal(ref.curve.control_points[[0, 3]], p0[[0, 3]])


def test_the_refined_curve_ends_safety_times_the_chord_inside_the_margin():
    # With a tool radius: the constraint is on the distance less the radius, and the
    # recorded clearance is that, certified.
    sc0 = _blocked(tool_radius=0.2)
    r = opah.plan(sc0, samples=500)
    sc, start = r.scenario, r.best
    ref = refine_joint(sc, start)
    assert ref.improved
    c = ref.curve
    assert opah.check_obstacles(
        c.control_points, [c.shape], sc.obstacles, sc.margin, sc.tool_radius, domain="any"
    )[0]
    full = opah.batch_clearance(
        c.control_points, np.array([c.shape]), sc.obstacles, sc.tool_radius, domain="any"
    )[0]
    assert ref.clearance == full
    # SLSQP meets its constraint to ~1e-12 of the chord: the clearance is the target.
    assert (ref.clearance - sc.margin) / sc.chord == pytest.approx(SAFETY, rel=1e-4)


def test_slsqp_gets_the_documented_problem(blocked, monkeypatch):
    sc, start = blocked
    seen = {}
    real = joint_refine.minimize

    def spy(fun, x0, **kw):
        seen.update(kw, x0=np.array(x0), fun=fun)
        return real(fun, x0, **kw)

    monkeypatch.setattr(joint_refine, "minimize", spy)
    deadline = 1e300
    refine_joint(sc, start, maxiter=37, deadline=deadline)
    d = sc.chord
    p0 = start.control_points
    scale = np.array([d] * 6 + [1.0] * 3)
    np.testing.assert_array_equal(seen["x0"], np.concatenate([p0[1], p0[2], start.shape]) / scale)
    assert seen["method"] == "SLSQP"
    assert seen["options"] == {"maxiter": 37, "ftol": 1e-12}
    assert callable(seen["callback"])
    # A and B: the box of start, goal, A0 and B0 widened by D/2; λ: the sampling box, a hair
    # of 1e-9 × its span inside; all in scaled units.
    lo_p, hi_p = p0.min(axis=0) - d / 2, p0.max(axis=0) + d / 2
    lo_l, hi_l = np.array(sc.shape_box.low), np.array(sc.shape_box.high)
    span = hi_l - lo_l
    want_lo = np.concatenate([lo_p, lo_p, lo_l + 1e-9 * span]) / scale
    want_hi = np.concatenate([hi_p, hi_p, hi_l - 1e-9 * span]) / scale
    got = np.array(seen["bounds"])
    np.testing.assert_allclose(got[:, 0], want_lo, rtol=1e-15, atol=0)
    np.testing.assert_allclose(got[:, 1], want_hi, rtol=1e-15, atol=0)
    # The constraint: certified clearance − (margin + SAFETY·D), at the scaled start.
    (con,) = seen["constraints"]
    assert con["type"] == "ineq"
    full = opah.batch_clearance(p0, np.array([start.shape]), sc.obstacles, sc.tool_radius)[0]
    # (x0 / scale × scale may differ from x0 in its last bit.)
    assert con["fun"](seen["x0"]) == pytest.approx(full - (sc.margin + SAFETY * d), abs=1e-12)
    assert seen["fun"](seen["x0"]) == pytest.approx(_reference_op(start, p0, sc), rel=1e-9)


def test_a_refinement_in_a_box_beyond_the_default_domain_stays_in_it(blocked):
    # λ2 ∈ (2.05, 2.8) lies outside the default domain (λ2 ≤ 2): every curve the refinement
    # scores and checks is in "any"; the refined λ is a hair inside the box, and its record's
    # clearance is the certified one of that curve.
    sc, start = blocked
    sc = sc.replace(shape_box=[[-1.0, 2.05, -1.0], [1.0, 2.8, 3.0]])
    s = opah.Curve(start.control_points, (0.0, 2.3, 0.0), domain="any")
    ref = refine_joint(sc, s)
    lam = np.array(ref.shape)
    lo, hi = np.array(sc.shape_box.low), np.array(sc.shape_box.high)
    assert np.all(lam > lo) and np.all(lam < hi)
    if ref.improved:
        c = ref.curve
        assert opah.check_obstacles(
            c.control_points, [c.shape], sc.obstacles, sc.margin, domain="any"
        )[0]
    assert ref.sample_op == pytest.approx(_reference_op(s, s.control_points, sc), rel=1e-9)


def _stub_scene(margin: float):
    return opah.Scenario(
        start=[0.0, 0.0, 0.0],
        goal=[10.0, 0.0, 0.0],
        obstacles=[opah.scene.Sphere([5.0, 4.0, 0.0], 1.0)],
        margin=margin,
    )


def test_the_margin_test_refuses_a_curve_whose_full_clearance_is_the_margin():
    # A straight polygon's λ = 0 curve at distance 3 of a sphere beside its middle: the full
    # clearance is 3 (attained), so a margin of exactly 3 is not certified, 3 − 1e-6 is.
    cp = np.array([[0.0, 0, 0], [10 / 3, 0, 0], [20 / 3, 0, 0], [10.0, 0, 0]])
    x = np.concatenate([cp[1], cp[2], np.zeros(3)])

    def unpack(v):
        return np.array([cp[0], v[0:3], v[3:6], cp[3]]), np.asarray(v[6:9])

    full = opah.batch_clearance(cp, np.zeros((1, 3)), _stub_scene(3.0).obstacles, 0.0)[0]
    assert full == pytest.approx(3.0, abs=1e-12)
    assert not joint_refine._is_certified(x, unpack, _stub_scene(float(full)))
    assert joint_refine._is_certified(x, unpack, _stub_scene(3.0 - 1e-6))
    nan = x.copy()
    nan[1] = math.nan
    assert not joint_refine._is_certified(nan, unpack, _stub_scene(1.0))
    # λ beyond the default domain (λ2 = 2.5 > 2): checked in "any", certified clear.
    far = x.copy()
    far[6:9] = (0.0, 2.5, 0.0)
    assert joint_refine._is_certified(far, unpack, _stub_scene(1.0))


#: Stand-ins for the unpacking and the scenario, which ``_certified_step`` hands to the test.
UNPACK, SCENE = object(), object()


def _certified_within(x0, reach):
    def check(y, unpack, sc):
        assert unpack is UNPACK and sc is SCENE
        return bool(np.linalg.norm(y - x0) <= reach)

    return check


@pytest.mark.parametrize("first", [1, 2, 5, BACKTRACK])
def test_the_step_backs_off_by_halves_to_the_first_certified_lower_point(monkeypatch, first):
    # Certified within 2⁻ᶠⁱʳˢᵗ·|x − x0| (+ a hair) of x0 (not the origin); OP falls along the step.
    x0 = np.full(9, 1.0)
    x = np.full(9, 4.0)
    reach = 0.5**first * np.linalg.norm(x - x0) * (1 + 1e-12)
    monkeypatch.setattr(joint_refine, "_is_certified", _certified_within(x0, reach))
    seen = []

    def op_of(y):
        seen.append(y.copy())
        return -float(y.sum())

    y, fy, ok = joint_refine._certified_step(x0, x, -9.0, op_of, UNPACK, SCENE)
    assert ok
    np.testing.assert_array_equal(y, x0 + 0.5**first * (x - x0))
    assert fy == -float(y.sum())
    assert len(seen) == 1  # OP only of the certified step


def test_the_step_takes_the_optimisers_point_when_certified_and_gives_up_after_the_last_halving(
    monkeypatch,
):
    x0 = np.full(9, 1.0)
    x = np.full(9, 4.0)
    monkeypatch.setattr(joint_refine, "_is_certified", _certified_within(x0, 1e9))
    y, fy, ok = joint_refine._certified_step(x0, x, -9.0, lambda v: -float(v.sum()), UNPACK, SCENE)
    assert ok and y is x and fy == -36.0
    # Only beyond the last halving: nothing certified, the start returned.
    reach = 0.5 ** (BACKTRACK + 1) * np.linalg.norm(x - x0) * (1 + 1e-12)
    monkeypatch.setattr(joint_refine, "_is_certified", _certified_within(x0, reach))
    y, fy, ok = joint_refine._certified_step(x0, x, 5.0, lambda v: -float(v.sum()), UNPACK, SCENE)
    assert not ok and y is x0 and fy == 5.0
    # A certified step whose OP is not lower (equal) is not taken.
    reach = 0.5 * np.linalg.norm(x - x0) * (1 + 1e-12)
    monkeypatch.setattr(joint_refine, "_is_certified", _certified_within(x0, reach))
    y, fy, ok = joint_refine._certified_step(x0, x, 0.0, lambda v: 0.0, UNPACK, SCENE)
    assert not ok and y is x0 and fy == 0.0


def _stub_minimize(monkeypatch, x_of):
    from scipy.optimize import OptimizeResult

    def stub(fun, x0, **kw):
        return OptimizeResult(x=x_of(np.asarray(x0)), nit=1, message="stub")

    monkeypatch.setattr(joint_refine, "minimize", stub)


def _x(curve):
    p = curve.control_points
    return np.concatenate([p[1], p[2], curve.shape])


def _step(sc, start, t):
    """x0 + t (x* − x0) from the start towards the real optimum x*, the optimiser's scaling,
    and its curve."""
    x0, xr = _x(start), _x(refine_joint(sc, start).curve)
    x = x0 + t * (xr - x0)
    cp = np.array([start.control_points[0], x[0:3], x[3:6], start.control_points[3]])
    scale = np.array([sc.chord] * 6 + [1.0] * 3)
    return x, scale, opah.Curve(cp, tuple(x[6:9]), domain="any")


def test_an_optimiser_point_past_the_constraint_is_halved_back_to_a_certified_one(
    blocked, monkeypatch, caplog
):
    # The optimiser "returns" twice the step to the real optimum, which crosses into the
    # sphere: not certified; the halfway point is the real optimum (to rounding), certified
    # and lower: that is the result.
    sc, start = blocked
    x0 = _x(start)
    far, scale, c = _step(sc, start, 2.0)
    assert not opah.check_obstacles(
        c.control_points, [c.shape], sc.obstacles, sc.margin, domain="any"
    )[0]
    _stub_minimize(monkeypatch, lambda z0: far / scale)
    with caplog.at_level("INFO", logger="opah.planning.joint_refine"):
        ref = refine_joint(sc, start)
    assert ref.improved and ref.message == "stub"
    assert _log_line(caplog) == (
        f"refine (joint): SLSQP improved after 1 iterations: OP {ref.sample_op:.9g} -> "
        f"{ref.op:.9g} (certified clear)"
    )
    half = x0 + 0.5 * (np.clip(far / scale * scale, -np.inf, np.inf) - x0)
    np.testing.assert_array_equal(_x(ref.curve), half)
    assert ref.op < ref.sample_op
    assert ref.clearance >= sc.margin


def _log_line(caplog) -> str:
    (rec,) = [r for r in caplog.records if r.name == "opah.planning.joint_refine"]
    return rec.getMessage()


def test_an_optimiser_that_does_not_move_is_not_an_improvement(blocked, monkeypatch, caplog):
    sc, start = blocked
    _stub_minimize(monkeypatch, lambda z0: z0)
    with caplog.at_level("INFO", logger="opah.planning.joint_refine"):
        ref = refine_joint(sc, start)
    assert not ref.improved and ref.curve is start and ref.op == ref.sample_op
    f0 = ref.sample_op
    assert _log_line(caplog) == (
        f"refine (joint): SLSQP kept the sample after 1 iterations: OP {f0:.9g} -> {f0:.9g} "
        "(certified clear)"
    )


def test_an_optimiser_point_that_nothing_certifies_keeps_the_sample(blocked, monkeypatch, caplog):
    sc, start = blocked
    _stub_minimize(monkeypatch, lambda z0: np.full_like(z0, np.nan))
    with caplog.at_level("INFO", logger="opah.planning.joint_refine"):
        ref = refine_joint(sc, start)
    assert not ref.improved and ref.curve is start
    f0 = ref.sample_op
    assert _log_line(caplog) == (
        f"refine (joint): SLSQP kept the sample after 1 iterations: OP {f0:.9g} -> {f0:.9g} "
        "(not certified clear)"
    )


def test_a_certified_point_of_higher_op_is_not_taken(blocked, monkeypatch):
    # The optimiser "returns" a step away from the optimum: certified, but OP higher than the
    # start's; the record keeps the start's OP and the optimiser's iteration count.
    sc, start = blocked
    away, scale, away_curve = _step(sc, start, -0.1)
    assert opah.check_obstacles(
        away_curve.control_points, [away_curve.shape], sc.obstacles, sc.margin, domain="any"
    )[0]
    assert _reference_op(away_curve, start.control_points, sc) > _reference_op(
        start, start.control_points, sc
    )
    _stub_minimize(monkeypatch, lambda z0: away / scale)
    ref = refine_joint(sc, start)
    assert not ref.improved and ref.curve is start
    assert ref.op == ref.sample_op and ref.iterations == 1
