"""The classical curve (λ = 0) of every polygon: the CBC the paper compares against."""

from __future__ import annotations

import numpy as np

from .. import _core
from ..curve.bezier import METRICS
from ..objectives import PRIMARY


def cbc_table(sc) -> dict:
    """{polygon, length, op, clearance, valid}: one entry per polygon.

    The scenario is already validated, so its values go to the core as they are. Every
    polygon's λ = 0 curve in one core call per pass (the values of one call per polygon)."""
    polygons = np.ascontiguousarray(sc.polygons(), dtype=np.float64)
    m = len(polygons)
    index = np.arange(m, dtype=np.int64)
    zero = np.zeros((m, 3))
    scene, rho = sc.obstacles.core, sc.tool_radius
    met = _core.batch_evaluate_runs(polygons, index, zero, "any", scene, rho, None)
    # Validity from the margin pass: a clearance within the tolerance of the margin fails.
    ok = _core.batch_evaluate_runs(polygons, index, zero, "any", scene, rho, sc.margin, None, False)
    return {
        "polygon": index.copy(),
        "length": np.asarray(met["length"], dtype=float),
        "op": _op(sc, met, polygons),
        "clearance": np.asarray(met["clearance"], dtype=float),
        "valid": np.asarray(ok["clearance"] >= sc.margin),
    }


def _op(sc, met, polygons) -> np.ndarray:
    """(m,) OP of each polygon's λ = 0 curve; the columns of other sources than the metrics
    (e.g. the smoothness terms), when weighed, per polygon."""
    obj = sc.objective
    cols = {n: met[n] for n in METRICS}
    if all(s == PRIMARY for s in obj.sources):
        return np.asarray(obj.op(cols), dtype=float)  # elementwise: each row its own
    zero = np.zeros((1, 3))
    return np.array(
        [
            float(obj.op({n: v[k : k + 1] for n, v in cols.items()}, p, zero)[0])
            for k, p in enumerate(polygons)
        ]
    )
