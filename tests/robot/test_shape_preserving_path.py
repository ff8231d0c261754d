"""What TOPP-RA bounds on the PCHIP path: the joint acceleration at both ends of every grid
interval, with that interval's own q'' at a waypoint (where it jumps).

Reference: toppra's own solution at its grid points (ṡ², s̈ per interval) and scipy's
PchipInterpolator, whose q'' from the left of a waypoint is evaluated one ulp before it.
"""

from __future__ import annotations

import numpy as np
import pytest
import toppra.algorithm as algo
import toppra.constraint as constraint
from scipy.interpolate import PchipInterpolator

from opah.robot.shape_preserving_path import LeftAccelerationConstraint, ShapePreservingPath


def zigzag():
    """(k,) path positions and (k, 3) joints with kinks, so that q'' jumps at the waypoints."""
    rng = np.random.default_rng(7)
    ss = np.linspace(0.0, 1.0, 25)
    q = np.cumsum(rng.uniform(-0.2, 0.3, size=(25, 3)), axis=0)
    return ss, q


def ends(acc):
    """max |q̈| / a at the starts and at the ends of the grid intervals (grid = waypoints)."""
    ss, q = zigzag()
    amax, vmax = np.array([2.0, 3.0, 4.0]), np.array([1.0, 1.2, 1.5])
    alim = np.column_stack([-amax, amax])
    pcs = [constraint.JointVelocityConstraint(np.column_stack([-vmax, vmax]))]
    pcs += [c(alim) for c in acc]
    inst = algo.TOPPRA(pcs, ShapePreservingPath(ss, q), gridpoints=ss)
    sdd, sd, _ = inst.compute_parameterization(0.0, 0.0)
    x, u = sd**2, sdd
    pp = PchipInterpolator(ss, q, axis=0)
    d1, d2 = pp.derivative(1), pp.derivative(2)
    before = np.nextafter(ss[1:], -np.inf)  # on the interval's own piece
    start = d1(ss[:-1]) * u[:, None] + d2(ss[:-1]) * x[:-1, None]
    end = d1(before) * u[:, None] + d2(before) * x[1:, None]
    return np.max(np.abs(start) / amax), np.max(np.abs(end) / amax)


def test_the_left_hand_rows_bound_the_end_of_every_interval():
    start, end = ends([constraint.JointAccelerationConstraint, LeftAccelerationConstraint])
    assert start <= 1.0 + 1e-6 and end <= 1.0 + 1e-6
    # Peaks reach the limit (the bound binds: a slower path would pass trivially).
    assert max(start, end) > 0.999


def test_without_them_the_end_of_an_interval_breaks_the_limit():
    start, end = ends([constraint.JointAccelerationConstraint])
    assert start <= 1.0 + 1e-6
    assert end > 1.1


@pytest.mark.parametrize("order", [0, 1, 2])
def test_left_hand_limits_are_the_previous_pieces(order):
    ss, q = zigzag()
    path, pp = ShapePreservingPath(ss, q), PchipInterpolator(ss, q, axis=0).derivative(order)
    np.testing.assert_allclose(
        path(ss[1:], order, left=True), pp(np.nextafter(ss[1:], -np.inf)), rtol=1e-9, atol=1e-9
    )
