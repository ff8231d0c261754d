"""The stages' entry points for values already validated (the route stage's segments, the
point certificate, curves built from checked arrays, the arm stage on a scene) give the same
bits as the public, validating functions, and the core still refuses bad values."""

from __future__ import annotations

import numpy as np
import pytest

import opah
from opah.curve.bezier import Curve
from opah.planning.fit import Segment, arc_curvature_energy, line_points
from opah.scene import Box, Capsule, Point, Scene, Sphere
from opah.scene.clearance import point_bound, point_clearance, segment_clearance


def _scene() -> Scene:
    return Scene(
        [
            Sphere([2.0, 1.0, 0.5], 0.4),
            Box([4.0, -1.0, 0.0], [0.5, 0.3, 0.6]),
            Capsule([1.0, -2.0, 1.0], [3.0, -1.5, 1.5], 0.2),
            Point([3.0, 2.0, -0.5]),
        ]
    )


def _curves(n=40, seed=5):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        cp = np.ascontiguousarray(rng.uniform(-1.0, 5.0, (4, 3)))
        lam = (float(rng.uniform(-2.9, 1.0)), -2.0 if rng.uniform() < 0.3 else 0.5, 0.7)
        yield cp, lam


def test_a_segment_is_the_curve_the_public_functions_build_bit_for_bit():
    scene = _scene()
    for cp, lam in _curves():
        seg = Segment.of(cp, lam)
        curve = Curve(cp, lam)
        assert seg.bound(scene.core) == opah.clearance(curve, scene).lower_bound
        assert seg.energy() == arc_curvature_energy(curve)
        assert seg.length() == curve.length()
        back = seg.curve()
        assert back.shape == curve.shape and back.domain == curve.domain
        np.testing.assert_array_equal(back.control_points, curve.control_points)
        assert not back.control_points.flags.writeable
        t = np.linspace(0.0, 1.0, 33)
        np.testing.assert_array_equal(back.evaluate(t), curve.evaluate(t))


def test_the_straight_segment_and_the_point_certificate_match_the_public_ones():
    scene = _scene()
    rng = np.random.default_rng(8)
    for _ in range(30):
        a, b = rng.uniform(-1.0, 5.0, (2, 3))
        seg = Segment.of(line_points(a, b))
        assert seg.bound(scene.core) == segment_clearance(a, b, scene).lower_bound
        assert point_bound(a, scene.core) == point_clearance(a, scene)
    # Inside the sphere: a certified bound of 0 (the distance to a solid), never above it.
    assert point_bound(np.array([2.0, 1.0, 0.5]), scene.core) <= 0.0


def test_curves_of_checked_values_equal_the_validated_ones_and_the_core_still_checks():
    p = np.array([[0.0, 0, 0], [1, 2, 0], [3, 2, 1], [4, 0, 0]])
    lam = np.array([0.5, -0.2, 1.0])
    a, b = Curve.of_checked(p, lam, "any"), Curve(p, lam, domain="any")
    assert a.shape == b.shape and a.domain == "any"
    np.testing.assert_array_equal(
        a.evaluate(np.linspace(0, 1, 9)), b.evaluate(np.linspace(0, 1, 9))
    )
    assert a.metrics() == b.metrics()
    with pytest.raises(opah.NonFiniteError):
        Curve.of_checked(p, np.array([np.nan, 0.0, 0.0]), "any")
    with pytest.raises(opah.DomainError):
        Segment.of(p, (0.0, 0.0, 3.5))
    with pytest.raises(opah.DegenerateError):
        Segment.of(np.array([[0.0, 0, 0], [1, 1, 0], [2, 1, 0], [0, 0, 0]]))


def test_the_route_stage_refuses_a_bad_time_budget_before_any_search():
    sc = opah.Scenario(start=[0, 0, 0], goal=[10, 0, 0], via=[[5.0, 3.0, 0.0]])
    for bad in (-1.0, float("nan"), True, "1"):
        with pytest.raises(opah.OpahError, match="time_budget"):
            opah.plan(sc, time_budget=bad)
