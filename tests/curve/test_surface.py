"""Ruled and developable surfaces (paper §5, docs/design.md §3), checked against numpy written here.

Independent references used below:
* ``r_np``: the curve from the basis of paper Eq. 1, written out in numpy (accepts complex t);
* ``dr_cs``: r'(t) by the complex step Im r(t + ih) / h, exact to rounding for a polynomial;
* 5-point finite-difference stencils in t, which are exact for polynomials of degree ≤ 4
  (first derivative) and ≤ 5 (second derivative): r has degree 4, so their only error is
  rounding, ≈ ε · (coordinate size) / h^order.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize_scalar

import opah
from opah import (
    ArrayShapeError,
    DegenerateError,
    DomainError,
    NonFiniteError,
    OpahError,
    RuledSurface,
    best_developable_partner,
    developable_partner,
    surface_summary,
)
from opah.paper import datafiles as paper_data

EPS = np.finfo(float).eps

# --- independent numpy reference -------------------------------------------------------------


def basis_np(t, lam):
    l1, l2, l3 = lam
    t = np.asarray(t)
    b0 = (1 - t) ** 3 * (1 - l1 * t)
    b1 = 3 * (1 - t) ** 2 * t * (1 + l1 / 3 * (1 - t) - l2 / 2 * t)
    b2 = 3 * (1 - t) * t**2 * (1 + l2 / 2 * (1 - t) - l3 / 3 * t)
    b3 = t**3 * (1 + l3 * (1 - t))
    return np.stack([b0, b1, b2, b3], axis=-1)


def r_np(P, lam, t):
    return basis_np(t, lam) @ np.asarray(P, dtype=float)


def dr_cs(P, lam, t, h=1e-30):
    return r_np(P, lam, np.asarray(t, dtype=float) + 1j * h).imag / h


def delta_np(Pa, la, Pb, lb, t):
    """Δ(t) = det[r_A', d, d'] with complex-step derivatives."""
    ra1 = dr_cs(Pa, la, t)
    d = r_np(Pb, lb, t) - r_np(Pa, la, t)
    d1 = dr_cs(Pb, lb, t) - dr_cs(Pa, la, t)
    return np.einsum("ij,ij->i", ra1, np.cross(d, d1)), ra1, d, d1


def d1_5(f, t, h):
    return (-f(t + 2 * h) + 8 * f(t + h) - 8 * f(t - h) + f(t - 2 * h)) / (12 * h)


def d2_5(f, t, h):
    return (-f(t + 2 * h) + 16 * f(t + h) - 30 * f(t) + 16 * f(t - h) - f(t - 2 * h)) / (12 * h * h)


# --- cases -----------------------------------------------------------------------------------

EXAMPLES = paper_data.examples()["examples"]


def paper_polygon(example: str, row: int) -> np.ndarray:
    e = EXAMPLES[example]
    inner = e["rows"][row - 1]
    return np.array([e["start"], inner[0], inner[1], e["goal"]], dtype=float)


# (example, row of r_k, λ of r_A, λ of r_B, developable?) from the paper's §5 text and captions.
PAPER_PAIRS = {
    "fig15": ("1", 4, (-1.2258, 0.2262, 0.3796), (-1.2134, 0.8085, 0.8449), False),
    "fig16": ("1", 4, (-1.2258, 0.2262, 0.3796), (-1.2258, 0.2262, 0.8449), True),
    "fig17": ("2", 5, (-1.8709, -0.4930, 0.5965), (0.1952, 0.9432, -0.1963), False),
    "fig18": ("2", 5, (-1.8709, -0.4930, 0.5965), (0.1952, -0.4930, 0.5965), True),
    "fig19": ("3", 5, (-0.8945, 0.8769, 1.1209), (-1.7566, 1.7882, 1.1029), False),
    "fig20": ("3", 5, (-0.8945, 1.7882, 1.1029), (-1.7566, 1.7882, 1.1029), True),
}


def paper_surface(name: str) -> RuledSurface:
    ex, row, la, lb, _ = PAPER_PAIRS[name]
    P = paper_polygon(ex, row)
    return RuledSurface(opah.Curve(P, la), opah.Curve(P, lb))


def random_case(seed: int):
    """A random 3-D polygon of random size and offset, and a λ in the paper box."""
    rng = np.random.default_rng(seed)
    size, offset = rng.uniform(0.01, 100.0), rng.uniform(0.0, 1000.0)
    P = rng.normal(size=(4, 3)) * size + rng.normal(size=3) * offset
    lam = opah.sample_shapes(1, seed=seed + 10_000)[0]
    return rng, P, lam


def random_pair(seed: int, changed: int):
    """Two curves on one random polygon whose λ differ in ``changed`` parameters."""
    rng, P, la = random_case(seed)
    lb = la.copy()
    for k in rng.choice(3, size=changed, replace=False):
        lo, hi = opah.PAPER_BOX.low[k], opah.PAPER_BOX.high[k]
        while abs(lb[k] - la[k]) < 0.1:
            lb[k] = rng.uniform(lo, hi)
    return P, la, lb


# --- developable partners ---------------------------------------------------------------------


@pytest.mark.parametrize("k", [1, 2, 3])
@pytest.mark.parametrize("seed", range(12))
def test_one_parameter_partner_is_developable(k, seed):
    rng, P, lam = random_case(seed)
    lo, hi = opah.PAPER_BOX.low[k - 1], opah.PAPER_BOX.high[k - 1]
    value = rng.uniform(lo, hi)
    c = opah.Curve(P, lam)
    partner = developable_partner(c, k, value)
    assert partner.shape[k - 1] == value
    assert all(partner.shape[j] == c.shape[j] for j in range(3) if j != k - 1)
    np.testing.assert_array_equal(partner.control_points, c.control_points)

    s = RuledSurface(c, partner)
    scale = s.scale
    # Exactly Δ ≡ 0. Computed, Δ is rounding only: a few ulps of the triple product, i.e.
    # ≲ 10 ε H with H = max||r_A'|| ||d|| ||d'|| ≤ ~4 scale³ for λ in the paper box (measured
    # over 300 random cases), so ≈ 1e-14 scale³; the bound 1e-12 scale³ leaves ~100×.
    assert s.max_developability() <= 1e-12 * scale**3
    assert s.is_developable()
    assert s.changed_parameters == (k,)

    # The independent numpy Δ (complex-step derivatives, d from two separately evaluated
    # curves) is also ~0. Its rounding is larger — d = r_B - r_A cancels coordinates of size
    # |offset| ≤ ~3000 — about ε · |offset| · max||r_A'|| max||d'||; bound it by that.
    t = np.linspace(0.0, 1.0, 101)
    dn, ra1, d, d1 = delta_np(P, lam, P, partner.shape, t)
    g = np.max(np.abs(P))
    rounding = (
        100 * EPS * g * np.max(np.linalg.norm(ra1, axis=1)) * np.max(np.linalg.norm(d1, axis=1))
    )
    assert np.max(np.abs(dn)) <= rounding + 1e-12 * scale**3

    # K ≡ 0 exactly. Computed, K = -M²/||W||² with W = R_v × R_t, M = d'·n = -Δ/||W||, and
    # the rounding of Δ = R_t · (d × d') is a few ε ||R_t|| ||d|| ||d'|| (d' ∥ d exactly).
    # So assert |K| ≤ (1e-12 ||R_t|| ||d|| ||d'||)² / ||W||⁴ pointwise (1e-12 ≈ 5000 ε) on
    # the regular interior, with R_t, d, d', W from the numpy reference.
    v = np.linspace(0.0, 1.0, 7)
    ti = np.linspace(0.01, 0.99, 99)
    K = s.gaussian_curvature(v, ti, grid=True)
    _, ra1, d, d1 = delta_np(P, lam, P, partner.shape, ti)
    R_t = ra1[None] + v[:, None, None] * d1[None]
    W = np.cross(d[None], R_t)
    wn = np.linalg.norm(W, axis=2)
    regular = wn > 1e-8 * np.max(wn)
    assert np.all(np.isfinite(K[regular]))
    size = np.linalg.norm(R_t, axis=2) * (np.linalg.norm(d, axis=1) * np.linalg.norm(d1, axis=1))
    bound = (1e-12 * size) ** 2 / wn**4
    assert np.all(np.abs(K[regular]) <= bound[regular])


@settings(max_examples=60, deadline=None, derandomize=True)
@given(
    k=st.sampled_from([1, 2, 3]),
    pts=st.lists(st.floats(-50, 50), min_size=12, max_size=12),
    lam=st.tuples(st.floats(-1.99, 0.99), st.floats(-0.99, 1.99), st.floats(-0.99, 2.99)),
    u=st.floats(0.0, 1.0),
)
def test_partner_developable_hypothesis(k, pts, lam, u):
    P = np.array(pts).reshape(4, 3)
    # P0 = P3 is no curve; E_k = P_k - P_{k-1} = 0 makes λ_k inert (d ≡ 0, no surface).
    assume(np.linalg.norm(P[3] - P[0]) > 1e-3 and np.linalg.norm(P[k] - P[k - 1]) > 1e-3)
    lo, hi = opah.PAPER_BOX.low[k - 1], opah.PAPER_BOX.high[k - 1]
    value = lo + (hi - lo) * (0.001 + 0.998 * u)
    if value == lam[k - 1]:
        return
    c = opah.Curve(P, lam)
    s = RuledSurface(c, developable_partner(c, k, value))
    # Same rounding argument as above: Δ / H is a few ulps.
    assert s.max_developability() <= 1e-12 * s.scale**3
    assert s.max_developability(normalized=True) <= 1e-13
    assert s.is_developable()


@pytest.mark.parametrize("changed", [2, 3])
@pytest.mark.parametrize("seed", range(8))
def test_two_or_three_changed_parameters_are_not_developable(changed, seed):
    P, la, lb = random_pair(seed, changed)
    s = RuledSurface(opah.Curve(P, la), opah.Curve(P, lb))
    assert len(s.changed_parameters) == changed
    # Generic, non-planar polygons with |Δλ_k| ≥ 0.1: Δ/H is ~1e-4..1e-1, far above 1e-10.
    assert s.max_developability(normalized=True) > 1e-7
    assert not s.is_developable()
    K = s.gaussian_curvature(0.5, np.linspace(0.05, 0.95, 19))
    assert np.all(K <= 0.0) and np.min(K) < 0.0


# --- the paper's pairs -------------------------------------------------------------------------


@pytest.mark.parametrize("name", sorted(PAPER_PAIRS))
def test_paper_pairs(name):
    ex, row, la, lb, developable = PAPER_PAIRS[name]
    s = paper_surface(name)
    assert s.is_developable() is developable
    summary = surface_summary(s)
    assert summary["developable"] is developable
    assert summary["tolerance"] == pytest.approx(1e-10 * s.developability_bound, rel=1e-15)
    # An independent Δ from the numpy reference on a dense grid agrees with the verdict.
    P = paper_polygon(ex, row)
    dn = delta_np(P, la, P, lb, np.linspace(0.0, 1.0, 2001))[0]
    if developable:
        assert len(s.changed_parameters) == 1
        # Rounding: coordinates ≤ 40, see test_one_parameter_partner_is_developable.
        assert s.max_developability(normalized=True) < 1e-14
        assert np.max(np.abs(dn)) < 1e-11 * s.developability_bound
    else:
        assert s.changed_parameters == (1, 2, 3)
        # Figs. 15, 17, 19 show Δ of order 1..10; relative to H it is 9e-4 .. 2e-2 here.
        assert s.max_developability(normalized=True) > 1e-4
        assert s.max_developability() == pytest.approx(np.max(np.abs(dn)), rel=1e-6)


def test_paper_fig16_is_the_developable_partner_of_fig15():
    c = opah.Curve(paper_polygon("1", 4), (-1.2258, 0.2262, 0.3796))
    partner = developable_partner(c, 3, 0.8449)
    assert partner.shape == (-1.2258, 0.2262, 0.8449)
    s = RuledSurface(c, partner)
    assert s.is_developable()
    assert s.max_developability() == paper_surface("fig16").max_developability()


# --- Δ and its maximum against independent computations --------------------------------------


SURFACES = {
    "fig15": lambda: paper_surface("fig15"),
    "fig19": lambda: paper_surface("fig19"),
    "random3": lambda: _random_surface(3),
    "two_polygons": lambda: _two_polygon_surface(5),
}


def _random_surface(seed):
    P, la, lb = random_pair(seed, 3)
    return RuledSurface(opah.Curve(P, la), opah.Curve(P, lb))


def _two_polygon_surface(seed):
    rng = np.random.default_rng(seed)
    Pa, Pb = rng.normal(size=(4, 3)) * 5, rng.normal(size=(4, 3)) * 5 + 3
    return RuledSurface(
        opah.Curve(Pa, opah.sample_shapes(1, seed=seed)[0]),
        opah.Curve(Pb, opah.sample_shapes(1, seed=seed + 1)[0]),
    )


def _reference(s: RuledSurface):
    a, b = s.curve_a, s.curve_b
    return a.control_points, a.shape, b.control_points, b.shape


@pytest.mark.parametrize("name", sorted(SURFACES))
def test_developability_against_numpy(name):
    s = SURFACES[name]()
    Pa, la, Pb, lb = _reference(s)
    t = np.linspace(0.0, 1.0, 257)
    dn = delta_np(Pa, la, Pb, lb, t)[0]
    H = s.developability_bound
    # Both sides are rounding-accurate (complex step has no truncation error): the gap is a
    # few ulps of H times the cancellation in d = r_B - r_A (coordinates ≤ 10 × scale here).
    np.testing.assert_allclose(s.developability(t), dn, rtol=0, atol=1e-12 * H)
    # The polynomial form agrees with the triple product.
    np.testing.assert_allclose(s.developability_polynomial(t), dn, rtol=0, atol=1e-11 * H)
    # Scalars in, floats out.
    assert isinstance(s.developability(0.3), float)
    d03 = delta_np(Pa, la, Pb, lb, np.array([0.3]))[0][0]
    assert s.developability(0.3) == pytest.approx(d03, abs=1e-12 * H)


@pytest.mark.parametrize("name", sorted(SURFACES))
def test_developability_against_finite_differences_of_the_surface(name):
    s = SURFACES[name]()
    h = 0.01
    t = np.linspace(0.03, 0.97, 95)  # t ± 2h stays inside [0, 1]

    def edge(v):
        return lambda tt: s.evaluate(v, tt)

    ra1 = d1_5(edge(0.0), t, h)  # R_t(0, t) = r_A'(t)
    d = s.evaluate(1.0, t) - s.evaluate(0.0, t)  # R_v = d (R is linear in v)
    d1 = d1_5(edge(1.0), t, h) - ra1  # R_vt = d'
    dfd = np.einsum("ij,ij->i", ra1, np.cross(d, d1))
    # The stencil is exact for degree 4; rounding ≈ ε · |R| / h ≈ 1e-12 |R| per derivative.
    np.testing.assert_allclose(
        s.developability(t), dfd, rtol=0, atol=1e-10 * s.developability_bound
    )


@pytest.mark.parametrize("name", sorted(SURFACES))
def test_max_developability_is_the_true_maximum(name):
    s = SURFACES[name]()
    m, tm = s.max_developability(), s.argmax_developability()
    assert abs(s.developability(tm)) == m
    t = np.linspace(0.0, 1.0, 100_001)
    samples = np.abs(s.developability(t))
    H = s.developability_bound
    # ≥ every sample (up to rounding of the evaluation, ~ε H) ...
    assert m >= samples.max() - 1e-14 * H
    # ... and the samples come within h²/8 · max|Δ''| ≈ 1e-9 · m of it (h = 1e-5).
    assert m - samples.max() <= 1e-7 * m
    # scipy's bounded Brent on -|Δ| around the best sample finds the same maximum.
    i = int(np.argmax(samples))
    lo, hi = t[max(i - 1, 0)], t[min(i + 1, len(t) - 1)]
    res = minimize_scalar(
        lambda x: -abs(s.developability(x)),
        bounds=(lo, hi),
        method="bounded",
        options={"xatol": 1e-13},
    )
    assert m == pytest.approx(-res.fun, rel=1e-12)
    assert 0.0 <= s.max_developability(normalized=True) <= 1.0
    assert s.max_developability(normalized=True) == pytest.approx(m / H, rel=1e-15)


def test_normalized_developability_is_scale_free_and_bounded():
    s = paper_surface("fig15")
    t = np.linspace(0.0, 1.0, 201)
    rel = s.developability(t, normalized=True)
    assert np.all(np.abs(rel) <= 1.0 + 1e-15)
    assert rel[0] == 0.0 and rel[-1] == 0.0  # d(0) = d(1) = 0 on a shared polygon
    # Scaling the polygon by 7 multiplies Δ by 7³ and leaves the scale-free forms alone.
    ex, row, la, lb, _ = PAPER_PAIRS["fig15"]
    P = paper_polygon(ex, row) * 7.0
    s7 = RuledSurface(opah.Curve(P, la), opah.Curve(P, lb))
    np.testing.assert_allclose(
        s7.developability(t),
        343 * s.developability(t),
        rtol=1e-12,
        atol=1e-12 * s7.developability_bound,
    )
    np.testing.assert_allclose(
        s7.developability(t[1:-1], normalized=True), rel[1:-1], rtol=1e-10, atol=1e-14
    )
    assert s7.max_developability(normalized=True) == pytest.approx(
        s.max_developability(normalized=True), rel=1e-12
    )


def test_rigid_motion_invariance():
    rng = np.random.default_rng(11)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    Q *= np.sign(np.linalg.det(Q))  # a rotation: det = +1 keeps the sign of Δ
    ex, row, la, lb, _ = PAPER_PAIRS["fig17"]
    P = paper_polygon(ex, row)
    Pm = P @ Q.T + np.array([1e3, -2e3, 5e2])
    s, sm = (RuledSurface(opah.Curve(p, la), opah.Curve(p, lb)) for p in (P, Pm))
    t = np.linspace(0, 1, 101)
    np.testing.assert_allclose(
        sm.developability(t), s.developability(t), rtol=0, atol=1e-12 * s.developability_bound
    )
    assert sm.is_developable() is s.is_developable() is False


# --- Gaussian curvature -------------------------------------------------------------------------


@pytest.mark.parametrize("name", sorted(SURFACES))
def test_gaussian_curvature_against_finite_difference_fundamental_forms(name):
    s = SURFACES[name]()
    Pa, la, Pb, lb = _reference(s)

    def R(v, t):  # the numpy reference surface, (1 - v) r_A + v r_B
        return (1 - v)[:, None] * r_np(Pa, la, t) + v[:, None] * r_np(Pb, lb, t)

    vv, tt = np.meshgrid(np.linspace(0.1, 0.9, 9), np.linspace(0.05, 0.95, 31), indexing="ij")
    v, t = vv.ravel(), tt.ravel()
    h, hv = 0.01, 0.05  # the stencils are exact in t (degree 4) and v (degree 1)
    R_t = d1_5(lambda x: R(v, x), t, h)
    R_tt = d2_5(lambda x: R(v, x), t, h)
    R_v = (R(v + hv, t) - R(v - hv, t)) / (2 * hv)
    R_vv = (R(v + hv, t) - 2 * R(v, t) + R(v - hv, t)) / hv**2
    R_vt = d1_5(lambda x: (R(v + hv, x) - R(v - hv, x)) / (2 * hv), t, h)
    E, F, G = (np.einsum("ij,ij->i", a, b) for a, b in ((R_v, R_v), (R_v, R_t), (R_t, R_t)))
    n = np.cross(R_v, R_t)
    n /= np.linalg.norm(n, axis=1)[:, None]
    L, M, N = (np.einsum("ij,ij->i", a, n) for a in (R_vv, R_vt, R_tt))
    K_fd = (L * N - M * M) / (E * G - F * F)

    K = s.gaussian_curvature(v, t)
    # Rounding in the stencils: ε |R| / h² ≈ 1e-10 relative for the second derivatives.
    np.testing.assert_allclose(K, K_fd, rtol=1e-6, atol=1e-9 * np.max(np.abs(K_fd)))
    # The cross-check of the docstring: K = -Δ² / ||R_v × R_t||⁴.
    W = np.linalg.norm(np.cross(R_v, R_t), axis=1)
    np.testing.assert_allclose(K, -(s.developability(t) ** 2) / W**4, rtol=1e-6)
    # Grid layout.
    Kg = s.gaussian_curvature(np.linspace(0.1, 0.9, 9), np.linspace(0.05, 0.95, 31), grid=True)
    np.testing.assert_array_equal(Kg.ravel(), K)


def test_gaussian_curvature_is_nan_only_at_singular_points():
    s = paper_surface("fig15")
    K = s.gaussian_curvature(np.linspace(0, 1, 5), np.linspace(0, 1, 11), grid=True)
    # d(0) = d(1) = 0 on a shared polygon: all v meet in one point, R_v = 0, no tangent plane.
    assert np.all(np.isnan(K[:, [0, -1]]))
    assert np.all(np.isfinite(K[:, 1:-1])) and np.all(K[:, 1:-1] < 0)
    assert isinstance(s.gaussian_curvature(0.5, 0.5), float)


# --- evaluation ---------------------------------------------------------------------------------


def test_evaluate_matches_the_curves():
    s = _two_polygon_surface(2)
    t = np.linspace(0, 1, 33)
    a, b = s.curve_a.evaluate(t), s.curve_b.evaluate(t)
    tol = 1e-13 * s.scale
    np.testing.assert_allclose(s.evaluate(0.0, t), a, rtol=0, atol=tol)
    np.testing.assert_allclose(s.evaluate(1.0, t), b, rtol=0, atol=tol)
    v = np.linspace(0, 1, 33)
    np.testing.assert_allclose(
        s.evaluate(v, t), (1 - v)[:, None] * a + v[:, None] * b, rtol=0, atol=tol
    )
    g = s.evaluate(v[:5], t, grid=True)
    assert g.shape == (5, 33, 3)
    np.testing.assert_allclose(g[3], (1 - v[3]) * a + v[3] * b, rtol=0, atol=tol)
    assert s.evaluate(0.25, 0.5).shape == (3,)
    assert s(0.25, t).shape == (33, 3)
    r = s.rulings(t)
    assert r.shape == (33, 2, 3)
    np.testing.assert_allclose(r[:, 0], a, rtol=0, atol=tol)
    np.testing.assert_allclose(r[:, 1], b, rtol=0, atol=tol)
    assert s.rulings(0.5).shape == (2, 3)


def test_planar_curves_give_a_planar_developable_surface():
    P = [[0, 0], [1, 2], [3, 2], [4, 0]]
    s = RuledSurface(opah.Curve(P, (0.5, -0.2, 1.0)), opah.Curve(P, (-1, 1, 2)))
    assert s.max_developability() == 0.0  # r_A', d, d' all lie in z = 0
    assert s.is_developable()
    verts, _ = s.to_mesh(4, 9)
    assert np.all(verts[:, 2] == 0.0)
    K = s.gaussian_curvature(0.5, np.linspace(0.1, 0.9, 9))
    assert np.all(K == 0.0)


# --- meshes ----------------------------------------------------------------------------------


def test_to_mesh_layout_and_orientation():
    s = paper_surface("fig15")
    nv, nt = 6, 201
    verts, faces = s.to_mesh(nv, nt)
    assert verts.shape == (nv * nt, 3) and verts.dtype == np.float64
    assert faces.dtype == np.int64 and faces.shape[1] == 3
    grid = s.evaluate(np.linspace(0, 1, nv), np.linspace(0, 1, nt), grid=True)
    np.testing.assert_array_equal(verts, grid.reshape(-1, 3))
    # Shared polygon: the first and last columns collapse to a point, so one triangle of each
    # of their (nv - 1) cells has zero area and is left out.
    assert len(faces) == 2 * (nv - 1) * (nt - 1) - 2 * (nv - 1)
    p = verts[faces]
    normal = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    assert np.all(np.linalg.norm(normal, axis=1) > 0)
    # Orientation: each face normal points along R_v × R_t at its centroid's (v, t). Checked
    # for t in [0.1, 0.9]: towards the pinched ends the rulings shrink to 0, the triangles
    # become slivers and their normals stop resolving the (fast-turning) tangent plane.
    iv, it = np.divmod(faces, nt)
    inner = (it.min(1) >= 0.1 * (nt - 1)) & (it.max(1) <= 0.9 * (nt - 1))
    normal, iv, it = normal[inner], iv[inner], it[inner]
    vc, tc = iv.mean(1) / (nv - 1), it.mean(1) / (nt - 1)
    Pa, la, Pb, lb = _reference(s)
    d = r_np(Pb, lb, tc) - r_np(Pa, la, tc)
    rt = dr_cs(Pa, la, tc) + vc[:, None] * (dr_cs(Pb, lb, tc) - dr_cs(Pa, la, tc))
    w = np.cross(d, rt)
    cos = np.einsum("ij,ij->i", normal, w) / np.linalg.norm(normal, axis=1)
    assert np.all(cos / np.linalg.norm(w, axis=1) > 0.9)


def test_to_mesh_two_polygons_keeps_every_face():
    s = _two_polygon_surface(4)
    _, faces = s.to_mesh(3, 5)
    assert faces.shape == (2 * 2 * 4, 3)
    assert faces.min() == 0 and faces.max() == 14


@pytest.mark.parametrize("ext", ["obj", "ply", "stl", "OBJ"])
def test_export_reads_back(tmp_path, ext):
    trimesh = pytest.importorskip("trimesh")
    s = paper_surface("fig19")
    verts, faces = s.to_mesh(7, 23)
    path = s.export(tmp_path / f"surface.{ext}", nv=7, nt=23)
    assert path.exists()
    m = trimesh.load(path, process=False, maintain_order=True)
    if ext.lower() == "stl":
        # STL holds float32 triangles and no shared vertices: compare the triangle soups.
        assert len(m.faces) == len(faces)
        np.testing.assert_array_equal(m.vertices[m.faces], verts[faces].astype(np.float32))
    else:
        # OBJ (17 significant digits) and PLY (double) keep float64 exactly.
        np.testing.assert_array_equal(m.vertices, verts)
        np.testing.assert_array_equal(m.faces, faces)


def test_to_obj_text():
    s = paper_surface("fig16")
    text = s.to_obj(3, 4)
    lines = text.splitlines()
    vs = np.array([[float(x) for x in ln.split()[1:]] for ln in lines if ln.startswith("v ")])
    fs = np.array([[int(x) for x in ln.split()[1:]] for ln in lines if ln.startswith("f ")])
    verts, faces = s.to_mesh(3, 4)
    np.testing.assert_array_equal(vs, verts)
    np.testing.assert_array_equal(fs - 1, faces)
    assert "developable = True" in text


def test_write_mesh_checks_its_input(tmp_path):
    from opah.mesh_io import write_mesh

    verts = np.zeros((3, 3))
    with pytest.raises(OpahError, match="faces"):
        write_mesh(tmp_path / "a.obj", verts, [[0, 1, 3]])
    with pytest.raises(ArrayShapeError, match="faces"):
        write_mesh(tmp_path / "a.obj", verts, [[0.0, 1.0, 2.0]])
    with pytest.raises(ArrayShapeError, match="vertices"):
        write_mesh(tmp_path / "a.obj", np.zeros((3, 2)), [[0, 1, 2]])
    with pytest.raises(NonFiniteError, match="vertices"):
        write_mesh(tmp_path / "a.ply", np.full((3, 3), np.nan), [[0, 1, 2]])
    with pytest.raises(OpahError, match="path"):
        write_mesh(tmp_path / "a.step", verts, [[0, 1, 2]])


def test_pickle_round_trip():
    import pickle

    s = paper_surface("fig15")
    s2 = pickle.loads(pickle.dumps(s))
    assert s2.curve_a == s.curve_a and s2.curve_b == s.curve_b
    assert s2.max_developability() == s.max_developability()


# --- summary -------------------------------------------------------------------------------------


def test_surface_summary_is_json_ready():
    s = paper_surface("fig17")
    out = surface_summary(s)
    json.dumps(out)  # plain floats, bools, lists
    assert out["max_abs_developability"] == s.max_developability()
    assert out["relative_developability"] == s.max_developability(normalized=True)
    assert out["developable"] is False and out["changed_parameters"] == [1, 2, 3]
    assert out["shape_a"] == [-1.8709, -0.4930, 0.5965]
    loose = surface_summary(s, tol=10 * out["max_abs_developability"])
    assert loose["developable"] is True
    assert s.is_developable(tol=out["max_abs_developability"]) is True
    assert s.is_developable(tol=0.999 * out["max_abs_developability"]) is False


# --- best developable partner ---------------------------------------------------------------------


def _brute_force(curve, metric, box, gap, feasible=None, n=4001):
    """min of batch_metrics[metric] over one-parameter partners on a dense grid."""
    best = (np.inf, None, None)
    for k in (1, 2, 3):
        lo, hi, own = box.low[k - 1], box.high[k - 1], curve.shape[k - 1]
        xs = np.linspace(lo, hi, n)[1:-1]
        xs = xs[np.abs(xs - own) >= gap]
        shapes = np.tile(curve.shape, (len(xs), 1))
        shapes[:, k - 1] = xs
        f = np.asarray(opah.batch_metrics(curve.control_points, shapes)[metric])
        if feasible is not None:
            ok = np.array([feasible(opah.Curve(curve.control_points, sh)) for sh in shapes])
            f = np.where(ok, f, np.inf)
        i = int(np.argmin(f))
        if f[i] < best[0]:
            best = (float(f[i]), k, float(xs[i]))
    return best


def test_best_developable_partner_minimises_the_objective():
    c = opah.Curve(paper_polygon("1", 4), (-1.2258, 0.2262, 0.3796))
    res = best_developable_partner(c, lambda x: x.length())
    assert res is not None
    assert res.original is c and res.curve.shape[res.index - 1] == res.value
    assert abs(res.value - c.shape[res.index - 1]) >= 0.1
    assert res.objective == pytest.approx(res.curve.length(), rel=1e-14)
    assert res.surface().is_developable()
    assert res.surface().changed_parameters == (res.index,)
    f_bf, k_bf, _ = _brute_force(c, "length", opah.PAPER_BOX, 0.1)
    assert res.index == k_bf
    # The grid + Brent answer is at least as good as a 4001-point grid (to the grid's h² error).
    assert res.objective <= f_bf * (1 + 1e-9)
    assert res.objective >= f_bf * (1 - 1e-5)
    # Deterministic.
    again = best_developable_partner(c, lambda x: x.length())
    assert (again.index, again.value, again.objective) == (res.index, res.value, res.objective)


def test_best_developable_partner_respects_feasibility():
    c = opah.Curve(paper_polygon("1", 4), (-1.2258, 0.2262, 0.3796))
    # An obstacle on the unconstrained optimum (λ3 → 3) blocks large λ3.
    obstacle = developable_partner(c, 3, 2.999).evaluate(0.5)

    def clear(x):  # sampled clearance ≥ 1.5 from one point: a stand-in for the planner's check
        return bool(
            np.min(np.linalg.norm(x.evaluate(np.linspace(0, 1, 201)) - obstacle, axis=1)) >= 1.5
        )

    free = best_developable_partner(c, lambda x: x.length())
    assert not clear(free.curve)

    res = best_developable_partner(c, lambda x: x.length(), clear)
    assert res is not None and clear(res.curve)
    assert res.objective > free.objective
    f_bf, _, _ = _brute_force(c, "length", opah.PAPER_BOX, 0.1, feasible=clear, n=801)
    assert res.objective <= f_bf * (1 + 1e-9)
    assert best_developable_partner(c, lambda x: x.length(), lambda x: False) is None


def test_best_developable_partner_options_and_errors():
    c = opah.Curve(paper_polygon("2", 5), (-1.8709, -0.4930, 0.5965))
    res = best_developable_partner(
        c, lambda x: x.jerk_energy(), indices=(2,), samples=16, refine=False, min_gap=0.0
    )
    assert res.index == 2 and res.evaluations <= 16
    with pytest.raises(NonFiniteError, match="objective"):
        best_developable_partner(c, lambda x: float("nan"))
    with pytest.raises(OpahError, match="samples"):
        best_developable_partner(c, lambda x: 1.0, samples=0)
    with pytest.raises(OpahError, match="index"):
        best_developable_partner(c, lambda x: 1.0, indices=(4,))
    with pytest.raises(OpahError, match="objective"):
        best_developable_partner(c, None)
    with pytest.raises(OpahError, match="min_gap"):
        best_developable_partner(c, lambda x: 1.0, min_gap=-1)
    # An inert λ_k (P_{k-1} = P_k) is skipped: its "partner" would be the same point set.
    Q = np.array([[0.0, 0, 0], [0, 0, 0], [1, 2, 0], [3, 1, 1]])
    q = opah.Curve(Q, (0.2, 0.1, 0.3))
    with pytest.raises(DegenerateError):
        RuledSurface(q, developable_partner(q, 1, -1.0))
    assert best_developable_partner(q, lambda x: x.length(), indices=(1,)) is None
    assert best_developable_partner(q, lambda x: x.length()).index in (2, 3)


# --- bad input ------------------------------------------------------------------------------------


def test_bad_input_raises_named_errors():
    P = paper_polygon("1", 4)
    a = opah.Curve(P, (-1.2258, 0.2262, 0.3796))
    s = RuledSurface(a, developable_partner(a, 1, 0.5))
    with pytest.raises(ArrayShapeError, match="curve_b"):
        RuledSurface(a, opah.Curve([[0, 0], [1, 2], [3, 2], [4, 0]]))
    with pytest.raises(OpahError, match="curve_a"):
        RuledSurface(P, a)
    with pytest.raises(DegenerateError, match="curve_b"):
        RuledSurface(a, opah.Curve(P, a.shape))
    with pytest.raises(NonFiniteError, match="v"):
        s.evaluate(np.nan, 0.5)
    with pytest.raises(NonFiniteError, match="t"):
        s.gaussian_curvature(0.5, [0.1, np.inf])
    with pytest.raises(OpahError, match="t"):
        s.developability(1.5)
    with pytest.raises(ArrayShapeError, match="v, t"):
        s.evaluate([0.1, 0.2], [0.1, 0.2, 0.3])
    for bad in (1, 0, -3):
        with pytest.raises(OpahError, match="nv"):
            s.to_mesh(bad, 10)
    with pytest.raises(OpahError, match="nt"):
        s.to_mesh(10, 1)
    with pytest.raises(OpahError, match="nt"):
        s.to_mesh(10, 2.5)
    with pytest.raises(OpahError, match="path"):
        s.export("surface.dxf")
    with pytest.raises(OpahError, match="tol"):
        s.is_developable(tol=-1.0)
    with pytest.raises(NonFiniteError, match="tol"):
        s.is_developable(tol=np.nan)
    with pytest.raises(OpahError, match="surface"):
        surface_summary(a)
    # developable_partner
    for bad in (0, 4, True, 1.0, "1"):
        with pytest.raises(OpahError, match="index"):
            developable_partner(a, bad, 0.5)
    with pytest.raises(NonFiniteError, match="value"):
        developable_partner(a, 2, np.nan)
    with pytest.raises(OpahError, match="value"):
        developable_partner(a, 1, a.shape[0])
    with pytest.raises(OpahError, match="value"):
        developable_partner(a, 1, "x")
    with pytest.raises(DomainError):
        developable_partner(a, 1, 1.5)
    assert developable_partner(a, 1, 1.5, domain="any").shape[0] == 1.5
    with pytest.raises(OpahError, match="curve"):
        developable_partner(P, 1, 0.5)
    # All of them are ValueErrors.
    with pytest.raises(ValueError):
        s.to_mesh(1, 1)
