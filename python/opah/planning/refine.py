"""Continuous refinement of the optimal λ (beyond the paper, docs/design.md §2).

Starting from the chosen curve's λ, scipy's SLSQP minimises OP(λ) over the sampling box
subject to clearance(λ) ≥ margin + δ. OP is evaluated with the single-curve metrics (tight
quadrature); gradients are forward differences (OP is smooth in λ; the clearance is a
minimum over obstacles, piecewise smooth). The refined λ is kept only if its clearance is
certified (the same margin test as the sweep) and its OP is lower than the sample's.

Where the constraint binds, SLSQP ends on its boundary, up to ~1e-13 on either side, and the
certified test reports clearances within its tolerance (1e-9 × the polygon's size) of the
margin invalid; so the constraint asks for a cushion δ = 1e-7 × the polygon's size (plus
1e-10 × the coordinates' and the margin's magnitude, where rounding raises that tolerance),
and the refined curve ends δ clear, its OP higher than the constrained optimum's by about
δ × the constraint's multiplier.
"""

from __future__ import annotations

import logging

import numpy as np
from scipy.optimize import minimize

from .. import _core
from ..curve.bezier import Curve
from ..scenario import Scenario
from .refinement import Refinement, stop_at

log = logging.getLogger(__name__)


def refine(
    scenario: Scenario, start: Curve, *, maxiter: int = 100, deadline: float | None = None
) -> Refinement:
    """Refines the curve ``start`` (the chosen pair's optimal one) under ``scenario``;
    ``deadline`` (a ``time.perf_counter()`` value) ends SLSQP at its next iteration.

    Returns:
        A :class:`~opah.planning.refinement.Refinement` comparing the refined curve, the
        sample it started from and the polygon's CBC (λ = 0).
    """
    sc = scenario
    p = start.control_points
    lo = np.array(sc.shape_box.low)
    hi = np.array(sc.shape_box.high)
    # The box may be open at its ends (the paper's is): stay a hair inside.
    span = hi - lo
    bounds = list(zip(lo + 1e-9 * span, hi - 1e-9 * span, strict=True))

    objective = sc.objective

    def op_of(lam):
        return objective.op(Curve(p, lam, domain="any").metrics(), p, lam)

    scene, rho = sc.obstacles.core, sc.tool_radius

    def clear_of(lam, margin=None):
        # The scenario is validated and λ stays inside its box: straight to the core.
        one = np.array([lam], dtype=np.float64)
        return float(_core.batch_clearance(p, one, scene, "any", rho, margin)[0])

    size = float(np.max(np.linalg.norm(p[:, None] - p[None], axis=2)))
    cushion = 1e-7 * size + 1e-10 * max(float(np.max(np.abs(p))), sc.margin)
    x0 = np.asarray(start.shape)
    f0 = op_of(x0)
    res = minimize(
        op_of,
        x0,
        method="SLSQP",
        bounds=bounds,
        constraints=[{"type": "ineq", "fun": lambda x: clear_of(x) - (sc.margin + cushion)}],
        options={"maxiter": maxiter, "ftol": 1e-12},
        callback=stop_at(deadline),
    )
    x = np.clip(res.x, [b[0] for b in bounds], [b[1] for b in bounds])
    certified = clear_of(x, sc.margin) >= sc.margin
    f = op_of(x)
    improved = bool(certified and f < f0)
    log.info(
        "refine: SLSQP %s after %d iterations: OP %.9g -> %.9g (%s)",
        "improved" if improved else "kept the sample",
        int(res.nit),
        f0,
        f,
        "certified clear" if certified else "not certified clear",
    )
    best = Curve(p, x, domain="any") if improved else start
    cbc = Curve(p, (0.0, 0.0, 0.0))
    return Refinement(
        shape=list(map(float, best.shape)),
        op=float(f if improved else f0),
        length=best.length(),
        clearance=clear_of(best.shape),
        sample_shape=list(map(float, start.shape)),
        sample_op=float(f0),
        sample_length=start.length(),
        cbc_op=float(op_of(np.zeros(3))),
        cbc_length=cbc.length(),
        improved=improved,
        iterations=int(res.nit),
        message=str(res.message),
        curve=best,
    )
