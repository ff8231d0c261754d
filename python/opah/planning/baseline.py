"""The classical curve (λ = 0) of every polygon: the CBC the paper compares against."""

from __future__ import annotations

import numpy as np

from .. import _core
from ..curve.bezier import METRICS


def cbc_table(sc, polygons=None) -> dict:
    """{polygon, length, op, clearance, valid}: one entry per polygon of ``sc`` (or of
    ``polygons`` (m, 4, 3): a free result's, whose one slot has no polygon of its own).

    The scenario is already validated, so its values go to the core as they are. Every
    polygon's λ = 0 curve in one core call per pass (the values of one call per polygon)."""
    polygons = np.ascontiguousarray(
        sc.polygons() if polygons is None else polygons, dtype=np.float64
    )
    m = len(polygons)
    zero = np.zeros((m, 3))
    scene, rho = sc.obstacles.core, sc.tool_radius
    # Row by row on its own polygon (one polygon per curve: the per-row batches are cheaper
    # than runs of one row each).
    met = _core.batch_metrics_per_polygon(polygons, zero, "any")
    clearance = _core.batch_clearance_per_polygon(polygons, zero, scene, "any", rho, None)
    # Validity from the margin pass: a clearance within the tolerance of the margin fails.
    margin = _core.batch_clearance_per_polygon(polygons, zero, scene, "any", rho, sc.margin)
    return {
        "polygon": np.arange(m, dtype=np.int64),
        "length": np.asarray(met["length"], dtype=float),
        "op": _op(sc, met, polygons),
        "clearance": np.asarray(clearance, dtype=float),
        "valid": np.asarray(margin >= sc.margin),
    }


def _op(sc, met, polygons) -> np.ndarray:
    """(m,) OP of each polygon's λ = 0 curve, each a curve on its own (as
    :meth:`opah.Curve.metrics` gives its metrics); the columns of other sources than the
    metrics (e.g. the smoothness terms), when weighed, for its polygon."""
    obj = sc.objective
    zero = np.zeros(3)
    return np.array(
        [
            float(obj.op({n: float(met[n][k]) for n in METRICS}, p, zero))
            for k, p in enumerate(polygons)
        ]
    )
