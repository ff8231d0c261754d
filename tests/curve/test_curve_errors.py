"""Every bad input of the curve core raises a ValueError subclass naming the argument."""

from __future__ import annotations

import numpy as np
import pytest

import opah
from opah import ArrayShapeError, DegenerateError, DomainError, NonFiniteError, OpahError

P = np.array([[0, 0, 0], [1, 2, 0.5], [3, -1, 2], [4, 1, 1]], dtype=float)


def test_all_errors_are_value_errors():
    for e in (ArrayShapeError, DegenerateError, DomainError, NonFiniteError):
        assert issubclass(e, OpahError) and issubclass(e, ValueError)


@pytest.mark.parametrize(
    ("cp", "err", "text"),
    [
        (np.zeros((5, 3)), ArrayShapeError, "control_points"),
        (np.zeros((4, 4)), ArrayShapeError, "control_points"),
        (np.zeros(12), ArrayShapeError, "control_points"),
        (
            np.where(np.arange(12).reshape(4, 3) == 4, np.nan, P),
            NonFiniteError,
            "control_points[1, 1]",
        ),
        (np.where(np.arange(12).reshape(4, 3) == 0, np.inf, P), NonFiniteError, "control_points"),
        (np.ones((4, 3)), DegenerateError, "all four control points are equal"),
        (np.array([[0, 0, 0], [1, 1, 0], [2, 0, 1], [0, 0, 0]], float), DegenerateError, "P0"),
        ([["a", "b", "c"]] * 4, OpahError, "control_points"),
    ],
)
def test_bad_control_points(cp, err, text):
    with pytest.raises(err, match=None) as info:
        opah.Curve(cp, (0, 0, 0))
    assert text in str(info.value)


@pytest.mark.parametrize(
    ("shape", "domain", "err", "text"),
    [
        ((0, 2.5, 0), "nonnegative", DomainError, "λ2 = 2.5"),
        ((-3.0, 0, 0), "nonnegative", DomainError, "λ1 = -3"),
        ((0, 0, 3.0), "nonnegative", DomainError, "λ3 = 3"),
        ((-2.0, 0, 0), "paper", DomainError, "λ1 = -2"),
        ((np.nan, 0, 0), "any", NonFiniteError, "λ1"),
        ((0, 0), "any", ArrayShapeError, "shape"),
        ((0, 0, 0), "wide", OpahError, "domain"),
    ],
)
def test_bad_shape(shape, domain, err, text):
    with pytest.raises(err) as info:
        opah.Curve(P, shape, domain=domain)
    assert text in str(info.value)


def test_outside_nonnegative_box_allowed_with_any():
    c = opah.Curve(P, (0.0, -2.5, 0.0), domain="any")
    assert np.isfinite(c.length())


def test_bad_t_and_order():
    c = opah.Curve(P)
    with pytest.raises(OpahError, match=r"t\[1\] = 1.5 is outside"):
        c.evaluate([0.5, 1.5])
    with pytest.raises(NonFiniteError, match="t"):
        c.curvature([np.nan])
    with pytest.raises(OpahError, match="order"):
        c.derivative(0.5, 5)
    with pytest.raises(OpahError, match="order"):
        c.derivative(0.5, 1.5)
    with pytest.raises(OpahError, match="t"):
        c.evaluate(np.zeros((2, 2)))
    with pytest.raises(OpahError, match="s"):
        c.parameter_at_length(c.length() * 1.1)


def test_batch_metrics_bad_shapes():
    with pytest.raises(ArrayShapeError, match="shapes"):
        opah.batch_metrics(P, np.zeros((10, 2)))
    bad = np.zeros((10, 3))
    bad[7, 2] = 3.5
    with pytest.raises(DomainError, match="row 7"):
        opah.batch_metrics(P, bad)
    bad[7, 2] = np.inf
    with pytest.raises(NonFiniteError, match="row 7"):
        opah.batch_metrics(P, bad)
    assert opah.batch_metrics(P, np.zeros((0, 3)))["length"].shape == (0,)


def test_sample_shapes_stays_in_the_box_and_is_seeded():
    a = opah.sample_shapes(10_000, seed=3)
    b = opah.sample_shapes(10_000, seed=3)
    c = opah.sample_shapes(10_000, seed=4)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    lo, hi = np.array(opah.PAPER_BOX.low), np.array(opah.PAPER_BOX.high)
    assert np.all(a > lo) and np.all(a < hi)
    s = opah.sample_shapes(1024, method="sobol", seed=1)
    assert np.all(s > lo) and np.all(s < hi)
    opah.batch_metrics(P, a, domain="paper")
    with pytest.raises(OpahError, match="shape_box"):
        opah.ShapeBox((1, 0, 0), (0, 1, 1))
