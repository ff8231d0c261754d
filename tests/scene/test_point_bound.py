"""The core's point bound: the certified distance of a point to a scene, as the route search's
validity checks call it; bitwise the bound of the tiny segment the Python code built for it."""

from __future__ import annotations

import numpy as np
import pytest

from opah import _core
from opah.errors import OpahError
from opah.scene import Scene
from opah.scene.kinds import Box, Point, Sphere


def _segment_bound(p: np.ndarray, scene) -> float:
    """The bound as the Python code computed it: the clearance lower bound of the cubic on
    p → p + step·x̂ (λ = 0), step = 1e-10·(1 + max |pᵢ|), tolerance max(step, 1e-12)."""
    step = 1e-10 * (1.0 + float(np.abs(p).max()))
    q = p.copy()
    q[0] += step
    cp = np.array([p, p + (q - p) / 3.0, p + 2.0 * (q - p) / 3.0, q])
    return float(_core.clearance(cp, np.zeros(3), scene, "nonnegative", max(step, 1e-12))[1])


def test_the_point_bound_is_bitwise_the_segment_bound_and_below_the_distance():
    scene = Scene(
        [
            Sphere([0.0, 0.0, 0.0], 1.0),
            Box([3.0, 0.0, 0.0], [0.5, 0.5, 0.5]),
            Point([0.0, 4.0, 0.0]),
        ]
    )
    rng = np.random.default_rng(7)
    for scale in (1e-3, 1.0, 1e3):
        for p in rng.uniform(-5, 5, (300, 3)) * scale:
            got = _core.point_bound(p, scene.core)
            assert got == _segment_bound(p, scene.core)
            # Certified: never above the exact distance to the nearest obstacle.
            exact = min(
                max(np.linalg.norm(p) - 1.0, 0.0),
                float(np.linalg.norm(np.maximum(np.abs(p - [3, 0, 0]) - 0.5, 0.0))),
                float(np.linalg.norm(p - [0, 4, 0])),
            )
            assert got <= exact + 1e-12 * (1 + scale)
            assert got >= exact - 1e-8 * (1 + scale)


def test_a_point_inside_an_obstacle_is_at_zero():
    scene = Scene([Sphere([0.0, 0.0, 0.0], 1.0)])
    assert _core.point_bound(np.array([0.1, 0.2, 0.0]), scene.core) == 0.0


@pytest.mark.parametrize("bad", [[np.nan, 0, 0], [0, np.inf, 0]])
def test_a_non_finite_point_is_an_error_naming_it(bad):
    scene = Scene([Sphere([0.0, 0.0, 0.0], 1.0)])
    with pytest.raises(OpahError, match="point"):
        _core.point_bound(np.array(bad, dtype=float), scene.core)


def test_a_point_of_the_wrong_shape_is_an_error_naming_it():
    scene = Scene([Sphere([0.0, 0.0, 0.0], 1.0)])
    with pytest.raises(OpahError, match="point"):
        _core.point_bound(np.zeros(2), scene.core)
