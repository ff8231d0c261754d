"""The curve core against the numpy reference and the exact properties of docs/design.md §1."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import opah
from opah.curve.reference import ReferenceCurve, vectorized_metrics
from opah.curve.reference import basis as reference_basis

# λ inside the non-negativity box (λ1 = -3 and λ3 = 3 excluded, as in domain "nonnegative").
lam1 = st.floats(-2.999, 1.0)
lam2 = st.floats(-2.0, 2.0)
lam3 = st.floats(-1.0, 2.999)
shapes = st.tuples(lam1, lam2, lam3)
ts = st.floats(0.0, 1.0)


def random_polygon(rng, scale=1.0):
    while True:
        p = rng.uniform(-scale, scale, (4, 3))
        if np.linalg.norm(p[3] - p[0]) > 1e-3 * scale:
            return p


@given(ts, shapes)
def test_basis_partition_of_unity_and_nonnegative(t, lam):
    b = opah.basis(t, lam)
    assert b.shape == (4,)
    # ~6 roundings of O(1) numbers each.
    assert abs(b.sum() - 1.0) <= 16 * np.finfo(float).eps
    assert np.all(b >= -4 * np.finfo(float).eps)


@given(ts, shapes)
def test_basis_symmetry_and_bernstein(t, lam):
    l1, l2, l3 = lam
    b = opah.basis(t, lam)
    m = opah.basis(1.0 - t, (-l3, -l2, -l1))
    np.testing.assert_allclose(b, m[::-1], rtol=0, atol=16 * np.finfo(float).eps)
    u = 1.0 - t
    bern = [u**3, 3 * u * u * t, 3 * u * t * t, t**3]
    np.testing.assert_allclose(opah.basis(t, (0, 0, 0)), bern, rtol=0, atol=4e-16)


def test_basis_matches_reference_array():
    t = np.linspace(0, 1, 101)
    lam = (-1.5, 1.0, -0.8)  # the solid lines of the paper's Fig. 1
    np.testing.assert_allclose(opah.basis(t, lam), reference_basis(t, lam), atol=1e-15)


@given(shapes, st.integers(0, 2**32 - 1))
def test_end_points_and_end_tangents(lam, seed):
    rng = np.random.default_rng(seed)
    p = random_polygon(rng, 10.0)
    c = opah.Curve(p, lam)
    np.testing.assert_array_equal(c.evaluate(0.0), p[0])
    np.testing.assert_array_equal(c.evaluate(1.0), p[3])
    np.testing.assert_allclose(c.derivative(0.0), (3 + lam[0]) * (p[1] - p[0]), atol=1e-12)
    np.testing.assert_allclose(c.derivative(1.0), (3 - lam[2]) * (p[3] - p[2]), atol=1e-12)


@given(shapes, shapes, st.floats(0, 1), st.integers(0, 2**32 - 1))
def test_curve_is_affine_in_lambda(a, b, w, seed):
    rng = np.random.default_rng(seed)
    p = random_polygon(rng, 5.0)
    t = rng.uniform(0, 1, 16)
    mix = tuple((1 - w) * x + w * y for x, y in zip(a, b, strict=True))
    lhs = opah.Curve(p, mix, domain="any").evaluate(t)
    rhs = (1 - w) * opah.Curve(p, a).evaluate(t) + w * opah.Curve(p, b).evaluate(t)
    np.testing.assert_allclose(lhs, rhs, atol=1e-13 * 5.0 * 8)


@given(shapes, st.integers(0, 2**32 - 1))
def test_derivatives_against_finite_differences(lam, seed):
    rng = np.random.default_rng(seed)
    p = random_polygon(rng)
    c = opah.Curve(p, lam)
    t = rng.uniform(0.05, 0.95, 8)
    h = 1e-5
    lower = [c.evaluate] + [lambda x, k=k: c.derivative(x, k) for k in (1, 2, 3)]
    for order in (1, 2, 3, 4):
        fd = (lower[order - 1](t + h) - lower[order - 1](t - h)) / (2 * h)
        # Central difference error O(h²|r^(k+2)|) + rounding O(ε/h) ≤ ~1e-7 for |P| ≤ 1.
        np.testing.assert_allclose(c.derivative(t, order), fd, rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("scale", [1e-2, 1.0, 1e3])
def test_parity_with_numpy_reference(scale):
    """Rust and the slow numpy reference agree to ≤ 1e-12 relative (docs/design.md §6)."""
    rng = np.random.default_rng(int(scale * 1000) + 7)
    t = np.linspace(0.0, 1.0, 33)
    for _ in range(25):
        p = random_polygon(rng, scale) + rng.uniform(-scale, scale, 3)
        lam = (rng.uniform(-2.99, 1), rng.uniform(-2, 2), rng.uniform(-1, 2.99))
        c, ref = opah.Curve(p, lam), ReferenceCurve(p, lam)
        size = np.abs(p).max()
        for order in range(5):
            got = c.evaluate(t) if order == 0 else c.derivative(t, order)
            want = ref.derivative(t, order)
            # Relative to the magnitude of that derivative over the curve (its natural scale).
            mag = max(np.abs(want).max(), size if order == 0 else 0.0)
            assert np.abs(got - want).max() <= 1e-12 * mag, (order, lam)
        k_ref = ref.curvature(t)
        np.testing.assert_allclose(c.curvature(t), k_ref, rtol=1e-12, atol=0)
        tau_ref = ref.torsion(t)
        np.testing.assert_allclose(
            c.torsion(t), tau_ref, rtol=1e-10, atol=1e-12 * np.abs(tau_ref).max()
        )
        assert abs(c.length() - ref.length()) <= 1e-12 * ref.length()
        assert abs(c.jerk_energy() - ref.jerk_energy()) <= 1e-12 * ref.jerk_energy()


def test_metrics_against_adaptive_reference():
    """Single-curve metrics vs scipy's adaptive QUADPACK on the reference polynomials."""
    rng = np.random.default_rng(11)
    for _ in range(6):
        p = random_polygon(rng, 20.0)
        lam = (rng.uniform(-2, 1), rng.uniform(-1, 2), rng.uniform(-1, 3))
        got, want = opah.Curve(p, lam).metrics(), ReferenceCurve(p, lam).metrics()
        for k in opah.METRICS:
            tol = 1e-12 if k in ("length", "jerk_energy", "distance_objective") else 1e-9
            assert abs(got[k] - want[k]) <= tol * abs(want[k]), k


def test_length_of_near_stationary_end_against_reference():
    """λ3 → 3 makes the end speed vanish: the adaptive rule still meets 1e-10 on length."""
    rng = np.random.default_rng(3)
    p = random_polygon(rng, 10.0)
    shapes = np.array([[0.2, -0.5, 3 - 10.0**-k] for k in range(1, 9)])
    m = opah.batch_metrics(p, shapes)
    for s, length in zip(shapes, m["length"], strict=True):
        ref = ReferenceCurve(p, s).length()
        assert abs(length - ref) <= 1e-10 * ref


def test_batch_metrics_against_reference_on_random_samples():
    rng = np.random.default_rng(5)
    p = random_polygon(rng, 30.0)
    s = opah.sample_shapes(40, seed=9)
    m = opah.batch_metrics(p, s)
    assert set(m) == set(opah.METRICS)
    for i in range(len(s)):
        ref = ReferenceCurve(p, s[i])
        assert abs(m["length"][i] - ref.length()) <= 1e-10 * ref.length()
        assert abs(m["jerk_energy"][i] - ref.jerk_energy()) <= 1e-12 * ref.jerk_energy()
        assert (
            abs(m["distance_objective"][i] - ref.distance_objective())
            <= 1e-8 * ref.distance_objective()
        )
        assert (
            abs(m["curvature_energy"][i] - ref.curvature_energy()) <= 1e-7 * ref.curvature_energy()
        )


def test_vectorized_numpy_reference_agrees_on_smooth_curves():
    """The benchmark's numpy implementation is right where a fixed rule can be."""
    p = np.array([[27.25, 9, 14], [22, 15, 12], [22, 14, 22], [37.25, 29, 29]])
    s = np.array([[0, 0, 0], [-1.2258, 0.2262, 0.3796]])
    v, m = vectorized_metrics(p, s, nodes=64), opah.batch_metrics(p, s)
    for k in opah.METRICS:
        np.testing.assert_allclose(v[k], m[k], rtol=1e-9)


def test_batch_metrics_deterministic_across_calls_and_equal_to_single():
    p = np.array([[0, 0, 0], [1, 2, 0.5], [3, -1, 2], [4, 1, 1]], dtype=float)
    s = opah.sample_shapes(5000, seed=1)
    a, b = opah.batch_metrics(p, s), opah.batch_metrics(p, s.copy())
    for k in opah.METRICS:
        np.testing.assert_array_equal(a[k], b[k])
    one = opah.Curve(p, s[17]).metrics()
    assert abs(one["length"] - a["length"][17]) <= 1e-10 * one["length"]


def test_arc_length_and_inverse():
    p = np.array([[0, 0, 0], [1, 2, 0.5], [3, -1, 2], [4, 1, 1]], dtype=float)
    c = opah.Curve(p, (0.3, -0.4, 1.2))
    ref = ReferenceCurve(p, c.shape)
    t = np.array([0.0, 0.1, 0.5, 0.77, 1.0])
    for ti, si in zip(t, c.arc_length(t), strict=True):
        assert abs(si - ref.arc_length(ti)) <= 1e-12 * c.length()
    s = np.linspace(0, c.length(), 11)
    back = c.arc_length(c.parameter_at_length(s))
    np.testing.assert_allclose(back, s, atol=1e-12 * c.length())


def test_two_dimensional_curves():
    p = np.array([[0, 0], [1, 2], [3, -1], [4, 1]], dtype=float)
    c = opah.Curve(p, (0.5, 0.2, -0.3))
    assert c.dim == 2 and c.evaluate(np.linspace(0, 1, 5)).shape == (5, 2)
    np.testing.assert_array_equal(c.torsion(np.linspace(0, 1, 9)), 0.0)
    p3 = np.concatenate([p, np.zeros((4, 1))], axis=1)
    c3 = opah.Curve(p3, c.shape)
    assert c.length() == pytest.approx(c3.length(), rel=1e-15)
    np.testing.assert_allclose(c.curvature([0.3]), c3.curvature([0.3]), rtol=1e-15)


def test_classical_curve_is_bernstein():
    p = np.array([[0, 0, 0], [1, 2, 0.5], [3, -1, 2], [4, 1, 1]], dtype=float)
    c = opah.Curve.classical(p)
    assert c.shape == (0.0, 0.0, 0.0)
    t = np.linspace(0, 1, 7)[:, None]
    bern = (
        (1 - t) ** 3 * p[0] + 3 * (1 - t) ** 2 * t * p[1] + 3 * (1 - t) * t**2 * p[2] + t**3 * p[3]
    )
    np.testing.assert_allclose(c.evaluate(t[:, 0]), bern, atol=1e-15 * 8)
    np.testing.assert_allclose(c.power_coefficients()[4], 0.0, atol=0)


def test_straight_line_torsion_is_zero_not_nan():
    p = np.array([[0, 0, 0], [1, 1, 1], [2, 2, 2], [3, 3, 3]], dtype=float)
    c = opah.Curve(p, (0.3, 0.1, -0.2))
    t = np.linspace(0, 1, 11)
    assert np.all(c.torsion(t) == 0.0)
    np.testing.assert_allclose(c.curvature(t), 0.0, atol=1e-12)
    m = c.metrics()
    assert all(np.isfinite(v) for v in m.values())


def test_scalar_and_array_returns():
    p = np.array([[0, 0, 0], [1, 2, 0.5], [3, -1, 2], [4, 1, 1]], dtype=float)
    c = opah.Curve(p)
    assert c.evaluate(0.5).shape == (3,)
    assert c.evaluate([0.5]).shape == (1, 3)
    assert isinstance(c.curvature(0.5), float)
    assert c.derivative(np.array([0.1, 0.2]), 3).shape == (2, 3)
