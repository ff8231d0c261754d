"""The classical curve (λ = 0) of every polygon: the CBC the paper compares against."""

from __future__ import annotations

import numpy as np

from ..evaluate import batch_metrics
from ..objectives import op_value
from ..scene.clearance import batch_clearance


def cbc_table(sc) -> dict:
    """{polygon, length, op, clearance, valid}: one entry per polygon."""
    rows: dict[str, list] = {"polygon": [], "length": [], "op": [], "clearance": [], "valid": []}
    zero = np.zeros((1, 3))
    for k, p in enumerate(sc.polygons()):
        met = batch_metrics(p, zero, domain="any")
        cl = float(batch_clearance(p, zero, sc.obstacles, sc.tool_radius, domain="any")[0])
        # Validity from the margin pass: a clearance within the tolerance of the margin fails.
        ok = batch_clearance(p, zero, sc.obstacles, sc.tool_radius, sc.margin, domain="any")[0]
        rows["polygon"].append(k)
        rows["length"].append(float(met["length"][0]))
        rows["op"].append(float(op_value(met, sc.weights, sc.chord, sc.normalize)[0]))
        rows["clearance"].append(cl)
        rows["valid"].append(bool(ok >= sc.margin))
    return {k: np.asarray(v) for k, v in rows.items()}
