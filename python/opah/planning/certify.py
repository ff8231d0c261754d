"""Stage 3, certify: the certified clearance of every kept curve.

The sweep's margin pass stops once a curve is decided; the kept curves get the full
certified clearance (as :func:`opah.batch_clearance` without a margin), for the table. The
scenario is already validated, so each polygon's curves go to the core as one batch.
"""

from __future__ import annotations

import numpy as np

from .. import _core
from .rank import Ranked


def certify(scenario, ranked: Ranked, polygons=None) -> tuple[np.ndarray, np.ndarray]:
    """(clearance (K,), partner_clearance (K,)) in scenario units, tool radius taken off;
    ``polygons`` (K, 4, 3): each kept pair's own polygon (the free family), one core batch."""
    sc = scenario
    if polygons is not None:
        cp = np.ascontiguousarray(polygons, dtype=np.float64)
        core = sc.obstacles.core
        return tuple(  # type: ignore[return-value]
            _core.batch_clearance_per_polygon(
                cp, np.ascontiguousarray(s), core, "any", sc.tool_radius
            )
            for s in (ranked.shape, ranked.partner_shape)
        )
    polys = sc.polygons()
    out = np.empty(len(ranked)), np.empty(len(ranked))
    for k in np.unique(ranked.polygon):
        sel = ranked.polygon == k
        for dst, shapes in zip(out, (ranked.shape, ranked.partner_shape), strict=True):
            dst[sel] = _core.batch_clearance(
                polys[k], shapes[sel], sc.obstacles.core, "any", sc.tool_radius
            )
    return out
