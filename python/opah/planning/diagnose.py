"""Why a scenario is infeasible: which obstacle blocked most often, from a subsample."""

from __future__ import annotations

from collections import Counter

import numpy as np

from .. import _core
from ..engine import Stream


def diagnose(sc, seed: np.random.SeedSequence, sampling: str, per_polygon: int = 64) -> str:
    """One line naming the obstacle that blocked most of ``per_polygon`` curves per polygon
    (the first of block 0 of the sweep's stream: ``seed``, ``sampling``), and the polygon
    blocked most often by one obstacle.

    The scenario is already validated: each polygon's curves are one batch of the core."""
    stream = Stream(seed, sc.samples, sc.shape_box, sampling)
    blocked: Counter = Counter()
    for k, p in enumerate(sc.polygons()):
        a, b = stream.shapes(k, 0)
        shapes = np.ascontiguousarray(np.concatenate([a, b])[:per_polygon])
        distance, nearest = _core.batch_nearest(p, shapes, sc.obstacles.core, "any")
        for d, ob in zip(distance - sc.tool_radius, nearest.tolist(), strict=True):
            if d < sc.margin and ob >= 0:
                blocked[(k, ob)] += 1
    if not blocked:
        return "no pair of curves cleared every obstacle"
    (k, ob), n = blocked.most_common(1)[0]
    by_ob: Counter = Counter()
    for (_, o), v in blocked.items():
        by_ob[o] += v
    ob_all, n_all = by_ob.most_common(1)[0]
    return (
        f"no pair of curves cleared every obstacle by the margin {sc.margin:g}: obstacle "
        f"{ob_all} ({sc.obstacles[ob_all].TYPE}) blocked most often ({n_all} of the sampled "
        f"curves), polygon {k + 1} most often against obstacle {ob} ({n})"
    )
