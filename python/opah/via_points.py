"""A scenario's via points: read, checked against the obstacles, and summarised.

``via = [[x, y, z], ...]`` in a scenario makes :func:`opah.plan` return a path of one segment
per leg, start → via[0] → … → goal (:mod:`opah.planning.route`).
"""

from __future__ import annotations

import numpy as np

from ._reader import FieldReader
from .scene.scene import Scene

__all__ = ["route_summary", "via_points"]


def via_points(value, reader: FieldReader, scene: Scene, clearance: float) -> np.ndarray:
    """(n, 3) read-only float64 via points, n ≥ 1, each finite and at least ``clearance``
    (margin + tool radius, scene units) from every obstacle; ``reader`` names the field
    (``via`` or ``via[i]``) and the file in its errors."""
    if isinstance(value, np.ndarray) and value.shape == (0,):
        value = value.reshape(0, 3)
    pts = reader.numbers(value, "via", want="[[x, y, z], ...]")
    if pts.ndim != 2 or pts.shape[1] != 3 or pts.shape[0] == 0:
        reader.fail(
            "via", f"expected a non-empty list of points [[x, y, z], ...], got shape {pts.shape}"
        )
    if len(scene):
        from .scene.clearance import point_clearance  # the core is loaded only when via is given

        for i, p in enumerate(pts):
            d = point_clearance(p, scene)
            if d < clearance:
                reader.fail(
                    f"via[{i}]",
                    f"({p[0]:.6g}, {p[1]:.6g}, {p[2]:.6g}) is {max(d, 0.0):.6g} from the obstacles, "
                    f"closer than the margin + tool radius {clearance:.6g}",
                )
    out = np.ascontiguousarray(pts, dtype=np.float64)
    out.flags.writeable = False
    return out


def route_summary(via, has_polygons: bool) -> str:
    """The words ``opah check`` adds when the route stage plans the scenario ("" otherwise)."""
    if via is not None:
        return f"; {len(via)} via point(s): one segment per leg (route stage)"
    if not has_polygons:
        return (
            "; no point obstacles: planned around the obstacles "
            "(route stage; a blocked chord needs opah[route])"
        )
    return ""
