"""The core's arc-length table (``Curve.arc_length_points``) against independent references.

References, none of which uses the core:
- ``opah.curve.reference.ReferenceCurve.arc_length``: scipy's adaptive ``quad`` of ||r'|| with the
  numpy polynomial derivative, epsrel 2e-14;
- the numpy table opah.robot used before the core had one (8-point Gauss–Legendre
  on 2048 intervals, inverted by interpolation and three Newton steps), here on the numpy
  reference curve.

Tolerances: the core stops each point at |s(t_i) − s_i| ≤ 1e-13 L and quad is good to ~2e-14,
so their arc lengths agree to 2e-13 L (a factor 2 for the sum of both); where the speed is
≥ v_min the parameters then agree to 2e-13 L / v_min.
"""

from __future__ import annotations

import numpy as np
import pytest

import opah
from opah.curve.reference import ReferenceCurve, arc_length_table
from opah.robot import arc_length_points

CASES = [
    ([[0, 0, 0], [1, 3, 0.5], [4, -1, 2], [5, 2, 1]], (0.0, 0.0, 0.0)),
    ([[27.25, 9, 14], [31, 19, 18], [33, 24, 25], [37.25, 29, 29]], (-1.5, 1.2, 2.4)),
    ([[0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 1]], (0.9, -0.9, -0.8)),
    ([[0, 0], [1, 2], [3, -1], [4, 0]], (-2.5, 1.9, 2.9)),  # a planar curve
]


@pytest.mark.parametrize(("cp", "shape"), CASES)
def test_arc_length_table_against_quad_and_the_numpy_table(cp, shape):
    curve = opah.Curve(cp, shape, domain="any")
    ref = ReferenceCurve(cp, shape)
    n = 41
    t, s = curve.arc_length_points(n)
    assert t.shape == s.shape == (n,) and t[0] == 0.0 and t[-1] == 1.0
    assert np.all(np.diff(t) > 0)
    np.testing.assert_array_equal(s, np.arange(n) / (n - 1))
    length = ref.length()
    got = np.array([ref.arc_length(ti) for ti in t])
    np.testing.assert_allclose(got, s * length, rtol=0, atol=2e-13 * length)
    tt = np.linspace(0, 1, 2001)
    v_min = np.linalg.norm(ref.derivative(tt, 1), axis=1).min()
    # The numpy table was documented (and tested) to ~1e-12 relative in s: 2e-12 L in s.
    np.testing.assert_allclose(t, arc_length_table(ref, n), rtol=0, atol=2e-12 * length / v_min)
    # robot's sampler is this table; exact=True inverts each point from 0 (same tolerance).
    t_robot, _ = arc_length_points(curve, n)
    np.testing.assert_array_equal(t_robot, t)
    t_exact, _ = arc_length_points(curve, n, exact=True)
    np.testing.assert_allclose(t_exact, t, rtol=0, atol=2e-13 * length / v_min)


def test_two_points_and_bad_input():
    curve = opah.Curve(*CASES[0], domain="any")
    t, s = curve.arc_length_points(2)
    assert t.tolist() == [0.0, 1.0] and s.tolist() == [0.0, 1.0]
    for bad in (1, 0, -3):
        with pytest.raises(opah.OpahError, match="n_points"):
            curve.arc_length_points(bad)
    for bad in (2.0, True, "5"):
        with pytest.raises(opah.OpahError, match="n_points"):
            curve.arc_length_points(bad)
    # A curve of zero length cannot be made: its polygon is refused first.
    with pytest.raises(opah.DegenerateError, match="control_points"):
        opah.Curve([[1, 1, 1]] * 4, (0, 0, 0), domain="any")
