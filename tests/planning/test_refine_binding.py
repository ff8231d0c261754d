"""The λ refinement where its clearance constraint binds, checked against the optimality
conditions computed independently with numpy.

Example 1's unconstrained OP optimum is 1.71 clear; at a margin of 1.75 (the best sample of
``plan(paper(1), samples=300, seed=2)`` is 1.787 clear) the constrained optimum lies on
clearance = margin. The reference is a numpy OP (a 256-node Gauss rule,
:func:`opah.curve.reference.vectorized_metrics`) and a dense numpy distance to the point
obstacles (:class:`ReferenceCurve`, refined by ``minimize_scalar``); their gradients are central
differences (h = 1e-5; the truncation error, ~h² × the third derivative, is below 1e-8).

At the refined λ the KKT conditions of min OP subject to clearance ≥ margin hold: ∇OP = μ ∇g
with μ > 0 (a stationary point of OP alone would have ∇OP = 0; here |∇OP| ≈ 0.65), and OP is
higher at every nearby point of the constraint surface. Tolerances: the refinement asks for a
cushion δ = 1e-7 × the polygon's size (2.7e-6 here) above the margin, so the clearance is
margin + δ; SLSQP (ftol 1e-12) and the differences leave ∇OP − μ∇g below 3e-6 of
|∇OP| (measured); 1e-4 is allowed.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

import opah
from opah.curve.reference import ReferenceCurve, vectorized_metrics
from opah.paper.examples import paper
from opah.planning.refine import refine

MARGIN = 1.75


@pytest.fixture(scope="module")
def example1():
    r = opah.plan(paper(1), samples=300, seed=2)
    return r.scenario, r.best


def _op(sc, p, lam) -> float:
    """Eq. 7, chord-normalised, from numpy metrics (the paper's four terms)."""
    m = {k: float(v[0]) for k, v in vectorized_metrics(p, [lam], nodes=256).items()}
    d = float(np.linalg.norm(sc.goal - sc.start))
    terms = {
        "jerk": m["jerk_energy"] / d**2,
        "curvature": m["curvature_energy"] * d**2,
        "distance": m["distance_objective"] / d,
        "length": m["length"] / d,
    }
    return sum(sc.objective.weight(k) * v for k, v in terms.items())


def _clearance(p, lam, points) -> float:
    """min over t and obstacles of the distance: 4001 samples, then a bounded 1-D refinement."""
    c = ReferenceCurve(p, lam)

    def g(t):
        return float(np.linalg.norm(c.derivative([t])[0] - points, axis=1).min())

    t = np.linspace(0.0, 1.0, 4001)
    d = np.linalg.norm(c.derivative(t)[:, None] - points[None], axis=2).min(axis=1)
    k = int(np.argmin(d))
    lo, hi = t[max(k - 1, 0)], t[min(k + 1, len(t) - 1)]
    return min(float(d[k]), minimize_scalar(g, bounds=(lo, hi), method="bounded").fun)


def _grad(fn, x, h=1e-5):
    return np.array([(fn(x + h * e) - fn(x - h * e)) / (2 * h) for e in np.eye(3)])


def test_the_refinement_ends_on_the_clearance_constraint_at_the_constrained_optimum(example1):
    sc, start = example1
    sc = sc.replace(margin=MARGIN)
    p = start.control_points
    pts = sc.waypoints

    def op(x):
        return _op(sc, p, x)

    def g(x):
        return _clearance(p, x, pts)

    assert g(start.shape) > MARGIN + 0.03  # the start is clear
    ref = refine(sc, start)
    assert ref.improved and ref.op < ref.sample_op
    x = np.asarray(ref.shape)
    assert ref.op == pytest.approx(op(x), rel=1e-9)
    lo, hi = np.asarray(sc.shape_box.low), np.asarray(sc.shape_box.high)
    assert np.all(x > lo + 0.1) and np.all(x < hi - 0.1)  # no bound is active
    # On the margin plus the cushion δ (from numpy: the largest control-point distance and
    # the largest coordinate), to 1e-9: SLSQP ends 1.3e-10 from its constraint's boundary
    # (measured), and δ's magnitude term is 3.7e-9 here.
    size = float(np.max(np.linalg.norm(p[:, None] - p[None], axis=2)))
    delta = 1e-7 * size + 1e-10 * max(float(np.abs(p).max()), MARGIN)
    assert g(x) - MARGIN == pytest.approx(delta, abs=1e-9)
    assert ref.clearance == pytest.approx(g(x), abs=1e-7)
    assert opah.check_obstacles(p, [ref.shape], sc.obstacles, MARGIN, domain="any")[0]
    # KKT: ∇OP = μ ∇g, μ > 0, and ∇OP far from 0 (the constraint binds).
    gf, gg = _grad(op, x), _grad(g, x)
    mu = float(gf @ gg / (gg @ gg))
    assert mu > 1.0 and np.linalg.norm(gf) > 0.5
    assert np.linalg.norm(gf - mu * gg) <= 1e-4 * np.linalg.norm(gf)
    # A minimum, not a saddle, on the constraint surface: points 0.02 away along it, each
    # brought back onto g = g(x) by Newton steps along ∇g, have a higher OP.
    level, n = g(x), gg / np.linalg.norm(gg)
    u = np.cross(n, [1.0, 0.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(n, u)
    for a in np.linspace(0.0, 2 * np.pi, 8, endpoint=False):
        y = x + 0.02 * (np.cos(a) * u + np.sin(a) * v)
        for _ in range(3):
            d = _grad(g, y)
            y = y + (level - g(y)) * d / (d @ d)
        assert abs(g(y) - level) < 1e-9
        assert op(y) > ref.op
