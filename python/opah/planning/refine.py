"""Continuous refinement of the optimal λ (beyond the paper, docs/design.md §2).

Starting from the chosen curve's λ, scipy's SLSQP minimises OP(λ) over the sampling box
subject to clearance(λ) ≥ margin. OP is evaluated with the single-curve metrics (tight
quadrature); gradients are forward differences (OP is smooth in λ; the clearance is a
minimum over obstacles, piecewise smooth). The refined λ is kept only if its clearance is
certified (the same margin test as the sweep) and its OP is lower than the sample's.
"""

from __future__ import annotations

import logging

import numpy as np
from scipy.optimize import minimize

from ..curve.bezier import Curve
from ..objectives import op_value
from ..scene.clearance import batch_clearance

log = logging.getLogger(__name__)


def refine(result, *, maxiter: int = 100) -> dict:
    """Refines ``result.best``; returns a dict comparing refined, best sample and CBC.

    Keys: ``shape``, ``op``, ``length``, ``clearance`` of the refined curve; ``sample_op``,
    ``sample_length`` of the best sample; ``cbc_op``, ``cbc_length`` of the polygon's CBC;
    ``improved`` (bool), ``iterations``, ``message``, ``curve`` (the refined
    :class:`opah.Curve`, or the sample when not improved).
    """
    sc = result.scenario
    start = result.pair.best
    p = start.control_points
    lo = np.array(sc.shape_box.low)
    hi = np.array(sc.shape_box.high)
    # The box may be open at its ends (the paper's is): stay a hair inside.
    span = hi - lo
    bounds = list(zip(lo + 1e-9 * span, hi - 1e-9 * span, strict=True))

    def op_of(lam):
        return op_value(Curve(p, lam, domain="any").metrics(), sc.weights, sc.chord, sc.normalize)

    def clear_of(lam):
        return float(
            batch_clearance(p, np.asarray([lam]), sc.obstacles, sc.tool_radius, domain="any")[0]
        )

    x0 = np.asarray(start.shape)
    f0 = op_of(x0)
    res = minimize(
        op_of,
        x0,
        method="SLSQP",
        bounds=bounds,
        constraints=[{"type": "ineq", "fun": lambda x: clear_of(x) - sc.margin}],
        options={"maxiter": maxiter, "ftol": 1e-12},
    )
    x = np.clip(res.x, [b[0] for b in bounds], [b[1] for b in bounds])
    certified = (
        batch_clearance(p, x[None, :], sc.obstacles, sc.tool_radius, sc.margin, domain="any")[0]
        >= sc.margin
    )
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
    return {
        "shape": list(map(float, best.shape)),
        "op": float(f if improved else f0),
        "length": best.length(),
        "clearance": clear_of(best.shape),
        "sample_shape": list(map(float, start.shape)),
        "sample_op": float(f0),
        "sample_length": start.length(),
        "cbc_op": float(op_of(np.zeros(3))),
        "cbc_length": cbc.length(),
        "improved": improved,
        "iterations": int(res.nit),
        "message": str(res.message),
        "curve": best,
    }
