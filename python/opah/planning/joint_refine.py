"""Refinement of the inner control points A, B and λ together (``plan(..., refine="joint")``).

The λ refinement (:mod:`opah.planning.refine`) moves λ on the chosen polygon; this one also
moves its inner control points. Variables x = (A, B, λ) ∈ R⁹, from the chosen curve; the start
and the goal stay. scipy's SLSQP minimises OP(x) subject to certified clearance(x) ≥ margin,
with bounds:

* λ in the scenario's sampling box (a hair inside, as the λ refinement);
* A and B each in the box spanned by start, goal and the chosen polygon's A₀ and B₀, widened
  by half the chord D on every side.

OP keeps the scenario's weights and normalisation and its meaning: O_d is the distance to the
*chosen* polygon (start, A₀, B₀, goal) — the line path through the obstacle points the plan
chose — not to the moving control points, which would reward pulling them onto the curve. It
is ∫Σ‖r − P_i‖ du by a fixed 64-point Gauss–Legendre rule on each quarter of [0, 1] (the
integrand is smooth; 1e-12 relative on the paper's curves), the other terms are the core's
single-curve metrics, the smoothness terms the core's when weighed. Both the start and the
candidate are scored by this one function.

Deterministic: SLSQP and the forward differences depend only on the inputs. The optimiser
aims at clearance ≥ margin + 10⁻⁶·D (its optimum usually lies on the constraint). A result is
kept only when its clearance passes the same certified margin check as every sampled curve
and its OP is lower than the start's; when the optimiser's point fails the check, the steps
halfway, a quarter, … (12 halvings) back towards the start are tried; failing all, the chosen
curve is returned unchanged.
"""

from __future__ import annotations

import logging

import numpy as np
from scipy.optimize import minimize

from ..curve.bezier import Curve
from ..scene.clearance import batch_clearance
from .refinement import Refinement, stop_at

log = logging.getLogger(__name__)

_X, _W = np.polynomial.legendre.leggauss(64)
#: Nodes and weights of the O_d rule: 64-point Gauss–Legendre on each quarter of [0, 1].
OD_NODES = np.concatenate([(q + (_X + 1) / 2) / 4 for q in range(4)])
OD_WEIGHTS = np.concatenate([_W / 8 for _ in range(4)])


def distance_objective(curve: Curve, points: np.ndarray) -> float:
    """∫₀¹ Σ_i ‖r(u) − P_i‖ du of ``curve`` to the four ``points`` (4, 3)."""
    r = curve.evaluate(OD_NODES)
    d = np.linalg.norm(r[:, None, :] - np.asarray(points)[None, :, :], axis=2).sum(axis=1)
    return float(d @ OD_WEIGHTS)


#: How far inside the margin (× the chord) the optimiser aims.
SAFETY = 1e-6
#: Halvings of the step from the start tried when the optimiser's point is not certified.
BACKTRACK = 12


def _is_certified(x, unpack, sc) -> bool:
    if not np.all(np.isfinite(x)):
        return False
    cp, lam = unpack(x)
    v = batch_clearance(cp, lam[None, :], sc.obstacles, sc.tool_radius, sc.margin, domain="any")
    return bool(v[0] >= sc.margin)


def _certified_step(x0, x, f0, op_of, unpack, sc):
    """(x, OP, certified): the optimiser's point if it passes the certified margin check,
    else the first of x0 + 2⁻ᵏ (x − x0), k = 1..BACKTRACK, that passes and lowers OP."""
    if _is_certified(x, unpack, sc):
        return x, op_of(x), True
    for k in range(1, BACKTRACK + 1):
        y = x0 + 0.5**k * (x - x0)
        if _is_certified(y, unpack, sc):
            fy = op_of(y)
            if fy < f0:
                return y, fy, True
    return x0, f0, False


def refine_joint(
    scenario, start: Curve, *, maxiter: int = 100, deadline: float | None = None
) -> Refinement:
    """Refines the curve ``start`` (the chosen pair's optimal one) over (A, B, λ) under
    ``scenario``: a :class:`~opah.planning.refinement.Refinement` with ``mode`` = "joint"
    (its ``curve`` has the moved control points); ``deadline`` (a ``time.perf_counter()``
    value) ends SLSQP at its next iteration."""
    sc = scenario
    p0 = np.asarray(start.control_points, dtype=float)
    lo = np.array(sc.shape_box.low)
    hi = np.array(sc.shape_box.high)
    span = hi - lo
    lam_bounds = list(zip(lo + 1e-9 * span, hi - 1e-9 * span, strict=True))
    half = 0.5 * sc.chord
    box_lo, box_hi = p0.min(axis=0) - half, p0.max(axis=0) + half
    pt_bounds = [(float(a), float(b)) for a, b in zip(box_lo, box_hi, strict=True)] * 2
    bounds = pt_bounds + lam_bounds
    blo, bhi = np.array([b[0] for b in bounds]), np.array([b[1] for b in bounds])

    def unpack(x):
        cp = np.array([p0[0], x[0:3], x[3:6], p0[3]])
        return cp, np.asarray(x[6:9])

    def op_of(x):
        cp, lam = unpack(x)
        c = Curve(cp, lam, domain="any")
        met = dict(c.metrics())
        met["distance_objective"] = distance_objective(c, p0)
        return float(sc.objective.op(met, cp, lam))

    def clear_of(x):
        cp, lam = unpack(x)
        return float(
            batch_clearance(cp, lam[None, :], sc.obstacles, sc.tool_radius, domain="any")[0]
        )

    x0 = np.concatenate([p0[1], p0[2], np.asarray(start.shape, dtype=float)])
    f0 = op_of(x0)
    # Scaled variables: points in units of the chord, λ as they are, so SLSQP's steps and
    # finite differences are balanced between the two.
    scale = np.concatenate([np.full(6, sc.chord), np.ones(3)])
    # The optimum usually lies on the constraint, where the certified margin check (which
    # fails a clearance within its tolerance of the margin) would refuse it: aim a little
    # inside, by SAFETY × D.
    target = sc.margin + SAFETY * sc.chord
    res = minimize(
        lambda z: op_of(z * scale),
        x0 / scale,
        method="SLSQP",
        bounds=list(zip(blo / scale, bhi / scale, strict=True)),
        constraints=[{"type": "ineq", "fun": lambda z: clear_of(z * scale) - target}],
        options={"maxiter": maxiter, "ftol": 1e-12},
        callback=stop_at(deadline),
    )
    x, f, certified = _certified_step(x0, np.clip(res.x * scale, blo, bhi), f0, op_of, unpack, sc)
    improved = bool(certified and f < f0)
    log.info(
        "refine (joint): SLSQP %s after %d iterations: OP %.9g -> %.9g (%s)",
        "improved" if improved else "kept the sample",
        int(res.nit),
        f0,
        f,
        "certified clear" if certified else "not certified clear",
    )
    cp, lam = unpack(x)
    best = Curve(cp, lam, domain="any") if improved else start
    cbc = Curve(p0, (0.0, 0.0, 0.0))
    return Refinement(
        shape=list(map(float, best.shape)),
        op=float(f if improved else f0),
        length=best.length(),
        clearance=float(
            batch_clearance(
                best.control_points,
                np.asarray([best.shape]),
                sc.obstacles,
                sc.tool_radius,
                domain="any",
            )[0]
        ),
        sample_shape=list(map(float, start.shape)),
        sample_op=float(f0),
        sample_length=start.length(),
        cbc_op=float(op_of(np.concatenate([p0[1], p0[2], np.zeros(3)]))),
        cbc_length=cbc.length(),
        improved=improved,
        iterations=int(res.nit),
        message=str(res.message),
        curve=best,
        mode="joint",
    )
