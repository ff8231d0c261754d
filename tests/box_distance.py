"""The least distance of points to a scene of axis-aligned boxes, in numpy (closed form: the
norm of each point's excess over a box's half extents), for checking certified clearances."""

from __future__ import annotations

import numpy as np


def box_distance(pts: np.ndarray, scene) -> float:
    """min over the (n, 3) points ``pts`` and the scene's boxes (each unrotated, asserted) of
    the Euclidean distance from the point to the box."""
    out = np.inf
    for ob in scene:
        np.testing.assert_array_equal(np.asarray(ob.rotation), np.eye(3))
        c, h = np.asarray(ob.center), np.asarray(ob.half_extents)
        out = min(out, float(np.linalg.norm(np.maximum(np.abs(pts - c) - h, 0.0), axis=1).min()))
    return out
