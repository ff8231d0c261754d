"""``opah.clearance``'s arguments reach the certificate: a path's segments each with the tool
radius and the tolerance, a tolerance asked for is the one reported, a tool radius beyond the
coordinates' magnitude limit is refused naming it, a curve of the wrong type is named.

References: a dense numpy distance (20001 samples of ``Curve.evaluate``, then scipy's bounded
minimiser around the closest sample) to point obstacles, exact to ~1e-12 on these curves."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

import opah
from opah.errors import OpahError

POINTS = np.array([[1.0, 1.5, 0.0], [3.0, 2.5, 0.5], [2.0, 4.0, -0.5]])
A = opah.Curve([[0, 0, 0], [1, 0, 0], [2, 1, 0], [2, 2, 0]], (0.2, 0.1, 0.3))
B = opah.Curve([[2, 2, 0], [2, 3, 0], [3, 4, 0], [4, 4, 0]], (0.4, 0.0, 0.1))


def _distance(curve) -> float:
    t = np.linspace(0.0, 1.0, 20001)
    d = np.linalg.norm(curve.evaluate(t)[:, None] - POINTS[None], axis=2).min(axis=1)
    k = int(np.argmin(d))

    def g(s):
        return float(np.linalg.norm(curve.evaluate(np.array([s]))[0] - POINTS, axis=1).min())

    lo, hi = t[max(k - 1, 0)], t[min(k + 1, len(t) - 1)]
    return min(float(d[k]), minimize_scalar(g, bounds=(lo, hi), options={"xatol": 1e-12}).fun)


def test_a_paths_segments_are_each_certified_with_the_radius_and_the_tolerance():
    rho, tol = 0.25, 1e-4
    path = opah.Path([A, B])
    out = opah.clearance(path, POINTS, tool_radius=rho, tolerance=tol)
    assert len(out.segments) == 2
    for seg, curve in zip(out.segments, (A, B), strict=True):
        truth = _distance(curve) - rho
        assert seg.lower_bound <= truth + 1e-12 <= seg.distance + 2e-12
        assert seg.distance - seg.lower_bound <= tol
        assert seg.tolerance == tol
    assert out.distance == pytest.approx(min(_distance(A), _distance(B)) - rho, abs=tol)


def test_the_tolerance_asked_for_is_the_one_used_and_reported():
    for tol in (1e-3, 1e-6):
        r = opah.clearance(A, POINTS, tolerance=tol)
        assert r.tolerance == tol
        assert r.lower_bound <= _distance(A) + 1e-12 <= r.distance + 2e-12
        assert r.distance - r.lower_bound <= tol
    default = opah.clearance(A, POINTS)
    size = max(np.linalg.norm(p - q) for p in A.control_points for q in A.control_points)
    assert default.tolerance == pytest.approx(1e-9 * size, rel=1e-12)


def test_a_tool_radius_beyond_the_magnitude_limit_is_refused_naming_it():
    with pytest.raises(OpahError) as e:
        opah.clearance(A, POINTS, tool_radius=1e60)
    assert str(e.value) == (
        "tool_radius = 1e60 exceeds 1e50 in magnitude: distances would overflow float64 "
        "(rescale the scene's units)"
    )


def test_a_curve_of_the_wrong_type_is_named():
    with pytest.raises(OpahError) as e:
        opah.clearance(A.control_points, POINTS)
    assert str(e.value) == "curve: expected an opah.Curve or an opah.Path, got ndarray"


def test_check_obstacles_defaults_to_the_papers_margin_of_one_half():
    # A's curve lies in z = 0 and ends at (2, 2, 0): a point at height h above that end is
    # exactly h away (a hand calculation: the distance is √(h² + its planar distance²)).
    shapes = np.array([A.shape])
    for h, clear in ((0.4, False), (0.6, True), (1.0, True)):
        point = np.array([[2.0, 2.0, h]])
        assert opah.check_obstacles(A.control_points, shapes, point).tolist() == [clear], h


def test_check_obstacles_names_a_bad_margin():
    shapes, point = np.array([A.shape]), np.array([[2.0, 2.0, 1.0]])
    for margin, message in (
        (-1, "margin: must be ≥ 0, got -1.0"),
        (
            1e60,
            "margin = 1e60 exceeds 1e50 in magnitude: distances would overflow float64 "
            "(rescale the scene's units)",
        ),
    ):
        with pytest.raises(OpahError) as e:
            opah.check_obstacles(A.control_points, shapes, point, margin)
        assert str(e.value) == message


# check_obstacles passes its margin, tolerance and domain on. The expected verdicts come from
# the numpy distance c of A to POINTS: a margin above c is never clear (whatever the
# tolerance), a margin more than the tolerance below c is clear (the certificate stops
# invalid on a curve point within the margin, which there is none, or on a bracket narrower
# than the tolerance that straddles the margin, or at the depth cap, which these coarse
# tolerances do not reach), and the verdict is `batch_clearance(..., margin) >= margin` with
# the same arguments.


def test_check_obstacles_never_calls_a_curve_clear_within_the_tolerance_below_the_margin():
    # At tolerance 0.3 the exact minimum is reported ~0.1 above c, so a check on the full
    # clearance instead of a margin check would call the margins c + 0.015 … c + 0.09 clear.
    c, tol = _distance(A), 0.3
    shapes = np.array([A.shape])
    for k in range(1, 20):
        m = c + tol * k / 20
        got = opah.check_obstacles(A.control_points, shapes, POINTS, margin=m, tolerance=tol)
        assert got.tolist() == [False], m
    for k in (1.05, 1.5, 2.5):
        m = c - tol * k
        got = opah.check_obstacles(A.control_points, shapes, POINTS, margin=m, tolerance=tol)
        assert got.tolist() == [True], m


def test_check_obstacles_decides_with_the_tolerance_asked_for():
    c, shapes = _distance(A), np.array([A.shape])
    for tol in (0.3, 0.1, 1e-6):
        for m in (c + 1e-4, c - 1e-4, c - 0.05, c - 0.2):
            v = opah.batch_clearance(A.control_points, shapes, POINTS, margin=m, tolerance=tol)
            got = opah.check_obstacles(A.control_points, shapes, POINTS, margin=m, tolerance=tol)
            assert got.tolist() == (v >= m).tolist(), (tol, m)
            if m > c:
                assert got.tolist() == [False]
            elif m < c - tol:
                assert got.tolist() == [True]
    # A margin 1e-4 below c is decided clear at the default tolerance (3e-9 × size) but may
    # not be at 0.1: here the bracket [lower bound, a curve point] straddles it first.
    m = c - 1e-4
    assert opah.check_obstacles(A.control_points, shapes, POINTS, margin=m).tolist() == [True]
    v = opah.batch_clearance(A.control_points, shapes, POINTS, margin=m, tolerance=0.1)
    assert v[0] < m
    with pytest.raises(OpahError) as e:
        opah.check_obstacles(A.control_points, shapes, POINTS, tolerance=-1)
    assert str(e.value) == "tolerance: must be > 0, got -1.0"


def test_check_obstacles_reads_the_shapes_in_the_domain_asked_for():
    # λ1 = -2.5 is inside "nonnegative"'s (-3, 1] but outside "paper"'s (-2, 1); λ1 = -5 is
    # inside "any" only. The verdicts against the numpy distance of that curve.
    for lam, domain in (((-2.5, 0.1, 0.3), "nonnegative"), ((-5.0, 0.1, 0.3), "any")):
        curve = opah.Curve(A.control_points, lam, domain=domain)
        c = _distance(curve)
        got = opah.check_obstacles(
            A.control_points, np.array([lam]), POINTS, c - 1e-6, domain=domain
        )
        assert got.tolist() == [True], domain
        got = opah.check_obstacles(
            A.control_points, np.array([lam]), POINTS, c + 1e-6, domain=domain
        )
        assert got.tolist() == [False], domain
    with pytest.raises(opah.errors.DomainError, match='domain "paper"'):
        opah.check_obstacles(
            A.control_points, np.array([(-2.5, 0.1, 0.3)]), POINTS, 0.1, domain="paper"
        )


def test_batch_clearance_reads_one_shape_as_one_row():
    c, size = _distance(A), 2 * np.sqrt(2)  # the polygon's size: |P0 − P3|
    for shapes in (A.shape, [A.shape], np.array([A.shape])):
        v = opah.batch_clearance(A.control_points, shapes, POINTS)
        assert v.shape == (1,)
        assert c - 1e-12 <= v[0] <= c + 1e-9 * size + 1e-12


def test_batch_clearances_arguments_are_named():
    why = "cannot be read as an array of numbers (could not convert string to float: np.str_('x'))"
    cp, sh = A.control_points, np.array([A.shape])
    bad_cp = [["x", 0, 0], *A.control_points[1:].tolist()]
    magnitude = (
        "exceeds 1e50 in magnitude: distances would overflow float64 (rescale the scene's units)"
    )
    for kwargs, message in (
        ({"control_points": bad_cp}, f"control_points: {why}"),
        ({"shapes": [["x", 0.1, 0.1]]}, f"shapes: {why}"),
        ({"shapes": [0.1, 0.2]}, "shapes: expected an array of shape (n, 3), got (2,)"),
        ({"tool_radius": -1}, "tool_radius: must be ≥ 0, got -1.0"),
        ({"tool_radius": 1e60}, f"tool_radius = 1e60 {magnitude}"),
        ({"margin": -1}, "margin: must be ≥ 0, got -1.0"),
        ({"margin": 1e60}, f"margin = 1e60 {magnitude}"),
    ):
        args = {"control_points": cp, "shapes": sh, "scene": POINTS, **kwargs}
        with pytest.raises(OpahError) as e:
            opah.batch_clearance(**args)
        assert str(e.value) == message
    # A margin of 0 is allowed: every curve is clear of it (a distance is ≥ 0).
    assert opah.batch_clearance(cp, sh, POINTS, margin=0.0)[0] >= 0.0


def test_batch_clearance_stops_on_a_cancelled_token():
    token = opah.CancelToken()
    token.cancel()
    with pytest.raises(opah.errors.Cancelled):
        opah.batch_clearance(A.control_points, np.array([A.shape] * 2000), POINTS, cancel=token)
