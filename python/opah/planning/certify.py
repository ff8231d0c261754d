"""Stage 3, certify: the certified clearance of every kept curve.

The sweep's margin pass stops once a curve is decided; the kept curves get the full
certified clearance (as :func:`opah.batch_clearance` without a margin), for the table. The
scenario is already validated, so each polygon's curves go to the core as one batch.
"""

from __future__ import annotations

import time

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


#: Kept pairs certified first when time is short, to measure the rate of the rest.
PILOT = 128
#: The share of the time left the rest of the certification may take: clustering the rows
#: certified costs about as much again (both ~6 µs a pair at K = 1000 on Example 1).
CERTIFY_SHARE = 0.4


def certify_by(scenario, ranked: Ranked, polygons, end: float):
    """(n, clearance (n,), partner_clearance (n,)): :func:`certify` of the best n kept pairs
    that the time before ``end`` (a ``time.perf_counter()`` value) allows, a time budget's
    certification. The first :data:`PILOT` pairs are certified whatever the clock, and give
    the rate; then as many more as fit in :data:`CERTIFY_SHARE` of the time left. Each row's
    clearance is the one :func:`certify` gives it (the rows are independent), so when every
    row fits, the result is :func:`certify`'s."""
    k = len(ranked)
    n0 = min(k, PILOT)
    t0 = time.perf_counter()
    first = certify(scenario, ranked.rows(0, n0), None if polygons is None else polygons[:n0])
    rate = (time.perf_counter() - t0) / max(n0, 1)
    room = CERTIFY_SHARE * (end - time.perf_counter())
    n = n0 if room <= 0 else min(k, n0 + int(room / max(rate, 1e-9)))
    if n == n0:
        return n0, first[0], first[1]
    rest = certify(scenario, ranked.rows(n0, n), None if polygons is None else polygons[n0:n])
    return n, np.concatenate([first[0], rest[0]]), np.concatenate([first[1], rest[1]])
