"""The obstacle constructors' checks: each bad argument is named word for word, a rotation
is accepted to the documented 7 digits and refused beyond, a convex hull's coplanarity test
is relative to its own size and position.

References: the box distance in its own frame, |max(|Rᵀ(p − c)| − h, 0)| (numpy), and a
tetrahedron's distance from a point above its apex (the apex: a hand calculation)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from opah.errors import OpahError
from opah.scene.clearance import point_clearance
from opah.scene.kinds import Box, Capsule, ConvexHull, Point, Sphere

SHAPE = "expected a point of shape (3,), got (2,)"
READ = "cannot be read as an array of numbers (could not convert string to float: np.str_('x'))"
TETRA = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
SQUARE = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]])


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: Point([1, 2]), f"at: {SHAPE}"),
        (lambda: Sphere([1, 2], 1), f"center: {SHAPE}"),
        (lambda: Sphere([0, 0, 0], -1), "radius: must be > 0, got -1.0"),
        (lambda: Box([1, 2], [1, 1, 1]), f"center: {SHAPE}"),
        (lambda: Box([0, 0, 0], [1, 1]), f"half_extents: {SHAPE}"),
        (lambda: Box([0, 0, 0], [1, -1, 1]), "half_extents: must be > 0, got -1.0"),
        (lambda: Capsule([1, 2], [0, 0, 0], 1), f"a: {SHAPE}"),
        (lambda: Capsule([0, 0, 0], [1, 2], 1), f"b: {SHAPE}"),
        (lambda: Capsule([0, 0, 0], [1, 1, 1], 0), "radius: must be > 0, got 0.0"),
        (lambda: ConvexHull(TETRA[:2]), "points: a convex hull needs ≥ 4 points, got 2"),
        (
            lambda: ConvexHull(np.zeros((5, 2))),
            "points: expected an array of shape (n, 3), got (5, 2)",
        ),
        (lambda: ConvexHull([["x", 0, 0], *TETRA[1:].tolist()]), f"points: {READ}"),
        (lambda: Box([0, 0, 0], [1, 1, 1], ["x", 0, 0, 0]), f"rotation: {READ}"),
        (
            lambda: Box([0, 0, 0], [1, 1, 1], [np.nan, 0, 0, 0]),
            "rotation: rotation[0] = nan is not finite",
        ),
        (
            lambda: Box([0, 0, 0], [1, 1, 1], [0, 0, 0, 0]),
            "rotation: the quaternion (w, x, y, z) is zero",
        ),
    ],
)
def test_a_bad_argument_is_named(make, message):
    with pytest.raises(OpahError) as e:
        make()
    assert str(e.value) == message


def test_a_rotation_printed_to_seven_digits_is_a_rotation_and_a_scaled_one_is_not():
    r = np.round(Rotation.from_rotvec([0.3, -0.5, 0.8]).as_matrix(), 7)
    error = np.abs(r.T @ r - np.eye(3)).max()
    assert 1e-8 < error < 1e-6  # beyond numpy's default atol, within the documented one
    box = Box([1.0, 2.0, 0.5], [0.5, 0.25, 1.0], r)
    rng = np.random.default_rng(5)
    for p in rng.uniform(-3, 5, (40, 3)):
        local = np.abs(box.rotation.T @ (p - box.center)) - box.half_extents
        truth = float(np.linalg.norm(np.maximum(local, 0.0)))
        # Entries rounded by ≤ 5e-8 move a box point ≲ 1e-7 × its distance from the centre.
        assert point_clearance(p, [box]) == pytest.approx(truth, abs=1e-6)
    for bad in (1.2 * np.eye(3), -np.eye(3), np.diag([1.0, 1.0, -1.0])):
        with pytest.raises(OpahError) as e:
            Box([0, 0, 0], [1, 1, 1], bad)
        assert str(e.value) == "rotation: must be a rotation matrix (RᵀR = I, det = +1)"


def test_four_points_make_a_hull_at_any_scale():
    for scale in (1.0, 1e-13, 1e6):
        hull = ConvexHull(TETRA * scale)
        # The nearest point of the tetrahedron to (0, 0, 3 s) is its apex (0, 0, s): 2 s away.
        got = point_clearance([0.0, 0.0, 3.0 * scale], [hull])
        assert 2.0 * scale * (1 - 1e-9) <= got <= 2.0 * scale * (1 + 1e-12)


def test_coplanar_hull_points_are_refused_relative_to_their_size_and_place():
    flat = "points: the hull points are coplanar: no solid"
    near_flat = SQUARE.copy()
    near_flat[3, 2] = 1e-13  # 1e-13 of its size off the plane
    for pts in (SQUARE + 100.0, near_flat, 1e3 * near_flat, 1e-3 * near_flat + 7.0):
        with pytest.raises(OpahError) as e:
            ConvexHull(pts)
        assert str(e.value) == flat
