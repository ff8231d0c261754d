"""Why a scenario is infeasible: which obstacle blocked most often, from a subsample."""

from __future__ import annotations

from collections import Counter

import numpy as np

from ..curve.bezier import Curve
from ..engine import Stream
from ..scene.clearance import clearance


def diagnose(sc, stream: Stream, per_polygon: int = 64) -> str:
    blocked: Counter = Counter()
    for k, p in enumerate(sc.polygons()):
        a, b = stream.shapes(k, 0)
        for lam in np.concatenate([a, b])[:per_polygon]:
            c = clearance(Curve(p, lam, domain="any"), sc.obstacles, sc.tool_radius)
            if c.distance < sc.margin and c.obstacle_index is not None:
                blocked[(k, c.obstacle_index)] += 1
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
