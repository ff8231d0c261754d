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
