"""One row per curve, for users who want the raw distribution (``opah sweep --out``).

:class:`CurveRows` is a streaming reducer: a block reduces to its rows (both curves of each
pair), which the engine hands to a sink in canonical block order instead of keeping them,
so memory stays bounded by the number of blocks in flight. Every curve gets its metrics and
its certified clearance (not only the margin decision), so this costs more than a summary.
"""

from __future__ import annotations

import numpy as np

from ..curve.bezier import METRICS
from ..scene.clearance import batch_clearance
from .reducers.base import Reducer

COLUMNS = (
    "polygon",
    "sample",
    "side",
    "lambda1",
    "lambda2",
    "lambda3",
    "clearance",
    "valid",
    *METRICS,
    "op",
)


class CurveRows(Reducer):
    """Rows {column: (2n,) array} of a block: side 0 (r(λ)) rows, then side 1 (r(λ*))."""

    name = "rows"
    streams = True
    needs_every_valid_curve = True

    def empty(self, spec) -> list:
        return []

    def block(self, data) -> list:
        sc = data.spec.scenario
        n = data.n
        cols: dict[str, list] = {c: [] for c in COLUMNS}
        every = np.arange(n)
        for side in (0, 1):
            sh = data.shapes[side]
            met = data.metrics(side, every)
            clear = batch_clearance(
                data.control_points,
                sh,
                sc.obstacles,
                sc.tool_radius,
                domain="any",
                cancel=data.cancel,
            )
            cols["polygon"].append(np.full(n, data.polygon, np.int32))
            cols["sample"].append(data.samples)
            cols["side"].append(np.full(n, side, np.int8))
            for j in range(3):
                cols[f"lambda{j + 1}"].append(sh[:, j])
            cols["clearance"].append(clear)
            cols["valid"].append(data.valid[side])
            for m in METRICS:
                cols[m].append(met[m])
            cols["op"].append(data.spec.op(met))
        return [{c: np.concatenate(v) for c, v in cols.items()}]

    def merge(self, a: list, b: list) -> list:
        return a + b  # within a task, in the task's block order

    def result(self, spec, partial):
        return None
