"""The classical curve (λ = 0) of every polygon: the CBC the paper compares against."""

from __future__ import annotations

import numpy as np

from .. import _core


def cbc_table(sc) -> dict:
    """{polygon, length, op, clearance, valid}: one entry per polygon.

    The scenario is already validated, so its values go to the core as they are."""
    rows: dict[str, list] = {"polygon": [], "length": [], "op": [], "clearance": [], "valid": []}
    zero = np.zeros((1, 3))
    scene, rho = sc.obstacles.core, sc.tool_radius
    for k, p in enumerate(sc.polygons()):
        met = _core.batch_metrics(p, zero, "any")
        cl = float(_core.batch_clearance(p, zero, scene, "any", rho)[0])
        # Validity from the margin pass: a clearance within the tolerance of the margin fails.
        ok = _core.batch_clearance(p, zero, scene, "any", rho, sc.margin)[0]
        rows["polygon"].append(k)
        rows["length"].append(float(met["length"][0]))
        rows["op"].append(float(sc.objective.op(met, p, zero)[0]))
        rows["clearance"].append(cl)
        rows["valid"].append(bool(ok >= sc.margin))
    return {k: np.asarray(v) for k, v in rows.items()}
