"""Arc-length jerk J and max κ (``opah.batch_smoothness``) against independent numpy/scipy values.

The reference builds r(t) from the basis of paper Eq. 1 as numpy polynomials (nothing from
opah), takes J in its Frenet form ∫ (κ_s² + κ⁴ + κ²τ²) ds with κ_s from the derivative of
κ² = ‖r' × r''‖² / ‖r'‖⁶ (the core uses the vector d³r/ds³ instead), integrated by scipy's
QUADPACK at 1e-12, and max κ from 10⁶ samples (each half from its own end's expansion) refined by scipy's bounded scalar minimiser.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.polynomial import Polynomial as P
from scipy import integrate, optimize

import opah
from opah.curve.smoothness import batch_smoothness

R4 = np.array([[27.25, 9, 14], [22, 15, 12], [22, 14, 22], [37.25, 29, 29]], dtype=float)
TWISTED = np.array([[0, 0, 0], [1, 2, 0.5], [3, -1, 2], [4, 1, 1]], dtype=float)


def _curve(points, lam):
    """r(t) per coordinate as a numpy Polynomial, from the basis of paper Eq. 1."""
    l1, l2, l3 = lam
    t, u = P([0, 1]), P([1, -1])
    b = [
        u**3 * (1 - l1 * t),
        3 * u**2 * t * (1 + l1 / 3 * u - l2 / 2 * t),
        3 * u * t**2 * (1 + l2 / 2 * u - l3 / 3 * t),
        t**3 * (1 + l3 * u),
    ]
    return [sum(b[i] * points[i, k] for i in range(4)) for k in range(3)]


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _half(points, lam):
    """The Frenet-form J density and κ of r on t ∈ [0, 1/2] (polynomials expanded at t = 0)."""
    r = _curve(points, lam)
    a, b, c = [p.deriv(1) for p in r], [p.deriv(2) for p in r], [p.deriv(3) for p in r]
    v2 = sum(x * x for x in a)
    w = _cross(a, b)
    w2 = sum(x * x for x in w)
    triple = sum(wk * ck for wk, ck in zip(w, c, strict=True))
    dw2, dv2 = w2.deriv(), v2.deriv()

    def frenet(t):
        v = np.sqrt(v2(t))
        wn = np.sqrt(w2(t))
        k = wn / v**3
        tau = triple(t) / w2(t)
        dk = dw2(t) / (2 * wn * v**3) - 1.5 * wn * dv2(t) / v**5
        return ((dk / v) ** 2 + k**4 + (k * tau) ** 2) * v

    def kappa(t):
        return np.sqrt(w2(t) / v2(t) ** 3)

    return frenet, kappa


def _reference(points, lam):
    # Each half from the power form expanded at its own end (the reversed polygon with
    # shape (−λ3, −λ2, −λ1) traces the same curve backwards, paper Eq. 1's symmetry): near a
    # slow end the far expansion loses digits to cancellation.
    halves = [_half(points, lam), _half(points[::-1], [-lam[2], -lam[1], -lam[0]])]
    jerk = 0.0
    best = 0.0
    ts = np.linspace(0, 0.5, 500_001)
    for frenet, kappa in halves:
        jerk += integrate.quad(frenet, 0, 0.5, epsabs=0, epsrel=1e-12, limit=1000)[0]
        i = int(np.argmax(kappa(ts)))
        lo, hi = ts[max(i - 1, 0)], ts[min(i + 1, len(ts) - 1)]
        res = optimize.minimize_scalar(
            lambda t, k=kappa: -k(t), bounds=(lo, hi), method="bounded", options={"xatol": 1e-14}
        )
        best = max(best, float(kappa(ts[i])), float(-res.fun))
    return jerk, best


def _shapes(n, seed):
    """λ in the paper's box; a quarter with λ3 ∈ [2.9, 2.999] (small end speed, κ peaks)."""
    rng = np.random.default_rng(seed)
    s = np.column_stack(
        [rng.uniform(-1.95, 0.95, n), rng.uniform(-0.95, 1.95, n), rng.uniform(-0.95, 2.9, n)]
    )
    s[: n // 4, 2] = rng.uniform(2.9, 2.999, n // 4)
    return s


@pytest.mark.parametrize("points", [R4, TWISTED], ids=["example1_r4", "twisted"])
def test_arc_jerk_and_max_curvature_match_an_independent_reference(points):
    s = _shapes(12, seed=5)
    m = batch_smoothness(points, s, domain="any")
    for i, lam in enumerate(s):
        jerk, kmax = _reference(points, lam)
        # J: 1e-8 requested (docs/accuracy.md), max κ: 1e-10 documented; the reference asks
        # 1e-12 of QUADPACK and brackets κ's peak to 1e-14 in t, so its own error (checked
        # once against exact rational arithmetic: 5e-13 at a peak on t = 1) cannot decide.
        assert abs(m["arc_jerk"][i] - jerk) <= 1e-8 * jerk, (lam, m["arc_jerk"][i], jerk)
        assert abs(m["max_curvature"][i] - kmax) <= 1e-10 * kmax, (lam, m["max_curvature"][i])


def test_invariant_under_reparametrisation_and_rigid_motion():
    # The paper's O_J changes when the same segment is traversed at another speed; J does
    # not: every λ on a straight polygon gives 0 and 0. And a rotation with a translation
    # leaves J and max κ unchanged (to rounding).
    straight = np.array([[0, 0, 0], [1, 1, 1], [2, 2, 2], [3, 3, 3]], dtype=float)
    lam = _shapes(20, seed=6)
    m = batch_smoothness(straight, lam, domain="any")
    assert np.all(m["arc_jerk"] == 0) and np.all(m["max_curvature"] == 0)
    oj = opah.batch_metrics(straight, lam, domain="any")["jerk_energy"]
    assert np.ptp(oj) > 0  # the parametric jerk does depend on λ
    q, _ = np.linalg.qr(np.random.default_rng(7).normal(size=(3, 3)))
    moved = TWISTED @ q.T + np.array([5.0, -3.0, 2.0])
    a, b = batch_smoothness(TWISTED, lam), batch_smoothness(moved, lam)
    for k in ("arc_jerk", "max_curvature"):
        np.testing.assert_allclose(a[k], b[k], rtol=1e-9)


def test_a_cusp_gives_infinity_and_bad_input_names_the_argument():
    m = batch_smoothness(R4, [[0.0, 0.0, 3.0]], domain="any")
    assert m["arc_jerk"][0] == np.inf and m["max_curvature"][0] == np.inf
    with pytest.raises(opah.OpahError, match="shapes"):
        batch_smoothness(R4, [[np.nan, 0, 0]])
    with pytest.raises(opah.OpahError, match="shapes"):
        batch_smoothness(R4, [[0.0, 0, 5.0]], domain="paper")
    with pytest.raises(opah.OpahError, match="control_points"):
        batch_smoothness(R4[:3], [[0.0, 0, 0]])


def test_weights_by_name_put_the_geometric_terms_into_op(tmp_path):
    from opah.paper.examples import paper

    sc = paper(1, weights={"length": 0.5, "arc_jerk": 0.5})
    assert sc.weights == (0, 0, 0, 0.5) and sc.smoothness_weights == (0.5, 0)
    p = tmp_path / "s.toml"
    sc.to_file(p)
    assert opah.Scenario.from_file(p) == sc
    assert paper(1).to_dict()["weights"] == [0.25] * 4  # the paper's files are unchanged
    r = opah.plan(sc, samples=1000)
    assert r.ok
    # Every kept pair's OP, recomputed here from the two metrics it weighs.
    c = r.candidates
    for i in range(0, c.rows, max(1, c.rows // 7)):
        cp = sc.polygons()[int(c.polygon[i])]
        for shape, op in ((c.shape[i], c.op[i]), (c.partner_shape[i], c.partner_op[i])):
            length = opah.Curve(cp, shape, domain="any").length()
            j = batch_smoothness(cp, shape, domain="any")["arc_jerk"][0]
            want = 0.5 * length / sc.chord + 0.5 * j * sc.chord**3
            assert abs(op - want) <= 1e-8 * want, (i, op, want)


@pytest.mark.parametrize(
    ("weights", "field"),
    [
        ({"lenght": 1.0}, "weights.lenght"),
        ({"length": 0.5}, "weights: must sum to 1"),
        ({"length": float("nan"), "arc_jerk": 1.0}, "weights.length"),
        ({"length": 2.0, "max_curvature": -1.0}, "weights: every weight must be ≥ 0"),
    ],
)
def test_bad_weights_by_name_name_the_field(weights, field):
    from opah.paper.examples import paper

    with pytest.raises(opah.OpahError, match=field):
        paper(1, weights=weights)
