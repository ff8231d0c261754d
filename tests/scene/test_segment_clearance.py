"""The straight-line clearances (segment, polyline, point) and the validity tests, against
closed-form numpy distances: a point's distance to a segment by projection onto it, clamped
(exact to rounding), a sphere's as that distance less its radius.

Tolerances: the certificates report a lower bound within 1e-9 × the segment's length below
the truth and a distance of an actual segment point above it; 1e-12 covers rounding."""

from __future__ import annotations

from itertools import pairwise

import numpy as np
import pytest

import opah
from opah.errors import OpahError
from opah.scene import Scene
from opah.scene.clearance import (
    ClearanceResult,
    PathClearance,
    point_bound,
    point_clearance,
    polyline_clearance,
    segment_clearance,
)
from opah.scene.kinds import Point, Sphere

CENTRES = np.array([[0.0, 0.0, 0.0], [3.0, 1.0, 0.5], [-1.0, 2.5, 1.0]])
RADII = np.array([0.5, 0.25, 0.75])
SCENE = Scene([Sphere(c, r) for c, r in zip(CENTRES, RADII, strict=True)])


def _segment_point(a, b, p):
    """(distance, t) from p to the segment a–b: the projection clamped to [0, 1]."""
    ab = b - a
    t = float(np.clip(np.dot(p - a, ab) / np.dot(ab, ab), 0.0, 1.0))
    return float(np.linalg.norm(a + t * ab - p)), t


def _segment_truth(a, b):
    """(clearance, t, index) of the segment a–b from SCENE."""
    out = [_segment_point(a, b, c) for c in CENTRES]
    d = [max(o[0] - r, 0.0) for o, r in zip(out, RADII, strict=True)]  # 0 inside
    k = int(np.argmin(d))
    return d[k], out[k][1], k


SEGMENTS = [
    ([-2.0, 1.0, 0.0], [2.0, 1.0, 0.0]),  # nearest the first sphere, inside
    ([2.0, -1.0, 0.0], [4.0, 3.0, 1.0]),  # through the second's centre: clearance 0
    ([-3.0, 3.0, 2.0], [-2.0, 4.0, 2.5]),  # nearest the third at its end a
    ([1.0, 0.2, -2.0], [1.2, 0.4, 2.0]),
]


@pytest.mark.parametrize(("a", "b"), SEGMENTS)
def test_a_segments_clearance_is_the_closed_form_distance(a, b):
    a, b = np.array(a), np.array(b)
    truth, t, k = _segment_truth(a, b)
    tol = 1e-9 * np.linalg.norm(b - a)
    for rho in (0.0, 0.1):
        r = segment_clearance(a, b, SCENE, rho)
        assert r.lower_bound <= truth - rho + 1e-12
        assert r.lower_bound >= truth - rho - tol - 1e-12
        assert truth - rho - 1e-12 <= r.distance <= truth - rho + tol + 1e-12
        assert r.obstacle_index == k
        assert r.obstacle == SCENE[k]
        assert r.tolerance == pytest.approx(tol, rel=1e-12)
        # The segment is r(t) = a + t (b − a): its reported point is that, near the projection.
        assert np.allclose(r.point, a + r.t * (b - a), atol=1e-12)
        if truth == 0.0:  # any point inside the sphere is at distance 0
            assert np.linalg.norm(r.point - CENTRES[k]) <= RADII[k]
        elif 0.0 < t < 1.0:
            assert r.t == pytest.approx(t, abs=1e-4)
        else:
            assert r.t == t


def test_a_segments_tolerance_is_the_one_asked_for():
    a, b = np.array(SEGMENTS[0][0]), np.array(SEGMENTS[0][1])
    truth = _segment_truth(a, b)[0]
    r = segment_clearance(a, b, SCENE, tolerance=0.2)
    assert r.tolerance == 0.2
    assert r.lower_bound <= truth + 1e-12 <= r.distance + 1e-12 <= r.lower_bound + 0.2


def test_a_polylines_clearance_is_its_least_edge_bound():
    pts = np.array([SEGMENTS[0][0], SEGMENTS[0][1], SEGMENTS[0][1], [4.0, 3.0, 1.0], [5, 5, 5]])
    truths = [_segment_truth(a, b)[0] for a, b in pairwise(pts) if not np.array_equal(a, b)]
    size = max(np.linalg.norm(b - a) for a, b in pairwise(pts))
    for rho in (0.0, 0.2):
        got = polyline_clearance(pts, SCENE, rho)
        assert min(truths) - rho - 1e-9 * size - 1e-12 <= got <= min(truths) - rho + 1e-12
    # An edge far from everything does not lift the least one, nor does the last one count alone.
    assert polyline_clearance(pts[2:], SCENE) == pytest.approx(min(truths[1:]), abs=1e-8)
    got = polyline_clearance(pts, SCENE, tolerance=0.3)
    assert min(truths) - 0.3 - 1e-12 <= got <= min(truths) + 1e-12


def test_a_polyline_needs_two_points_in_rows():
    for bad in (np.zeros((1, 3)), np.zeros(3)):
        with pytest.raises(OpahError) as e:
            polyline_clearance(bad, SCENE)
        assert str(e.value) == f"points: expected (n, 3) with n ≥ 2, got shape {bad.shape}"


def test_a_polyline_of_one_repeated_point_has_no_edge():
    assert polyline_clearance(np.ones((3, 3)), SCENE) == np.inf


def test_a_points_clearance_is_its_distance_less_the_radius():
    rng = np.random.default_rng(3)
    for p in rng.uniform(-4, 4, (50, 3)):
        truth = float(np.min(np.linalg.norm(CENTRES - p, axis=1) - RADII))
        truth = max(truth, 0.0)
        step = 1e-10 * (1 + np.abs(p).max())
        for rho in (0.0, 0.3):
            got = point_clearance(p, SCENE, rho)
            assert truth - rho - 2 * step - 1e-12 <= got <= truth - rho + 1e-12
        assert point_bound(p, SCENE.core) == point_clearance(p, SCENE)
        assert point_clearance(list(p), [Point(CENTRES[0])]) == pytest.approx(
            np.linalg.norm(p - CENTRES[0]), abs=2 * step + 1e-12
        )


def test_a_points_arguments_are_named():
    with pytest.raises(OpahError) as e:
        point_clearance([0.0, 1.0], SCENE)
    assert str(e.value) == "point: expected shape (3,), got (2,)"
    with pytest.raises(OpahError) as e:
        point_clearance([0.0, 1.0, 2.0], SCENE, -1.0)
    assert str(e.value) == "tool_radius: must be ≥ 0, got -1.0"
    with pytest.raises(OpahError) as e:
        segment_clearance([0.0, 1.0, 2.0], [0.0, 1.0], SCENE)
    assert str(e.value) == "b: expected the shape of a, (3,), got (2,)"
    with pytest.raises(OpahError) as e:
        segment_clearance(np.zeros((2, 3)), np.ones((2, 3)), SCENE)
    assert str(e.value) == "a: expected shape (3,), got (2, 3)"


def _result(lower: float, distance: float) -> ClearanceResult:
    return ClearanceResult(distance, 0.5, np.zeros(3), 0, lower, distance - lower)


def test_validity_is_decided_on_the_lower_bound_and_holds_at_the_margin():
    r = _result(0.5, 0.5 + 1e-9)
    assert r.is_valid(0.5)
    assert not r.is_valid(np.nextafter(0.5, 1.0))
    assert not r.is_valid(0.5 + 5e-10)  # the distance would say clear; the bound does not
    path = PathClearance((_result(0.7, 0.8), r, _result(0.6, 0.9)))
    assert path.is_valid(0.5)
    assert not path.is_valid(np.nextafter(0.5, 1.0))
    assert path.lower_bound == 0.5
    assert path.distance == 0.5 + 1e-9
    assert path.segment == 1
    assert path.tolerance == pytest.approx(0.3)


def test_a_segment_that_enters_a_sphere_is_not_valid_at_any_margin():
    r = segment_clearance([-2.0, 0.0, 0.0], [2.0, 0.0, 0.0], SCENE)
    assert r.distance == 0.0 and r.lower_bound == 0.0
    assert r.is_valid(0.0)
    assert not r.is_valid(1e-300)
    assert isinstance(
        opah.clearance(
            opah.Path([opah.Curve(np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0.0]]))]), SCENE
        ),
        PathClearance,
    )


def test_unreadable_coordinates_are_named():
    why = "cannot be read as an array of numbers (could not convert string to float: np.str_('x'))"
    bad, ok = ["x", 1, 2], [0.0, 0.0, 1.0]
    for call, name in (
        (lambda: point_clearance(bad, SCENE), "point"),
        (lambda: polyline_clearance([bad, ok], SCENE), "points"),
        (lambda: segment_clearance(bad, ok, SCENE), "a"),
        (lambda: segment_clearance(ok, bad, SCENE), "b"),
    ):
        with pytest.raises(OpahError) as e:
            call()
        assert str(e.value) == f"{name}: {why}"


def test_a_points_tool_radius_beyond_the_magnitude_limit_is_refused_naming_it():
    with pytest.raises(OpahError) as e:
        point_clearance([0.0, 0.0, 5.0], SCENE, 1e60)
    assert str(e.value) == (
        "tool_radius = 1e60 exceeds 1e50 in magnitude: distances would overflow float64 "
        "(rescale the scene's units)"
    )


def test_a_polyline_of_two_points_is_its_segment_measured_at_the_tolerance_asked_for():
    a, b = np.array(SEGMENTS[0][0]), np.array(SEGMENTS[0][1])
    truth = _segment_truth(a, b)[0]
    got = polyline_clearance(np.array([a, b]), SCENE)
    assert truth - 1e-9 * np.linalg.norm(b - a) - 1e-12 <= got <= truth + 1e-12
    # "Each edge is measured exactly as by segment_clearance", with the tolerance given (a
    # segment's chord bound is 0, so its bound hardly depends on the tolerance: a tolerance
    # passed on is seen by its check).
    coarse = segment_clearance(a, b, SCENE, tolerance=0.3).lower_bound
    assert polyline_clearance(np.array([a, b]), SCENE, tolerance=0.3) == coarse
    with pytest.raises(OpahError) as e:
        polyline_clearance(np.array([a, b]), SCENE, tolerance=-1)
    assert str(e.value) == "tolerance: must be > 0, got -1.0"


def test_every_curve_is_clear_at_margin_zero_even_through_an_obstacle():
    # Clearance without a tool is a distance, ≥ 0 by definition, so clearance ≥ 0 always holds;
    # this line through the first sphere's centre has clearance exactly 0.
    line = np.array([[-2.0, 0, 0], [-1.0, 0, 0], [1.0, 0, 0], [2.0, 0, 0]])
    assert opah.check_obstacles(line, [[0.0, 0.0, 0.0]], SCENE, 0.0).tolist() == [True]
    assert opah.check_obstacles(line, [[0.0, 0.0, 0.0]], SCENE, 1e-12).tolist() == [False]


def test_a_segment_in_an_empty_scene_is_infinitely_clear_of_no_obstacle():
    r = segment_clearance([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], Scene([]), 0.5)
    assert r.distance == np.inf and r.lower_bound == np.inf
    assert r.obstacle_index is None and r.obstacle is None
