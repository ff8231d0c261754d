"""Batches whose rows each carry their own control polygon: (polygon_s, λ_s), s = 0..S−1.

The ``"free"`` family (:mod:`opah.engine.free_stream`) draws a polygon per sample; these are
its batch calls, in the core, parallel, GIL released. Row s is bitwise what the one-polygon
call (:func:`opah.batch_metrics`, :func:`opah.batch_clearance`,
:func:`opah.curve.batch_smoothness`) gives for polygon s alone, whatever the number of threads.

>>> import numpy as np
>>> p = np.array([[[0, 0, 0], [1, 1, 0], [2, 1, 0], [3, 0, 0]],
...               [[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]]], dtype=float)
>>> m = batch_metrics_per_polygon(p, np.zeros((2, 3)))
>>> round(float(m["length"][1]), 12)  # the second polygon is straight: the chord
3.0
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from . import _core
from ._validate import as_array, positive
from .curve.bezier import check_accuracy, check_domain
from .errors import ArrayShapeError
from .scene.scene import as_scene

__all__ = [
    "batch_clearance_per_polygon",
    "batch_jerk_energy_per_polygon",
    "batch_metrics_per_polygon",
    "batch_smoothness_per_polygon",
]


def _rows(control_points, shapes) -> tuple[np.ndarray, np.ndarray]:
    cp = as_array(control_points, "control_points")
    sh = as_array(shapes, "shapes")
    if cp.ndim != 3 or cp.shape[1:] != (4, 3):
        raise ArrayShapeError(
            f"control_points: expected an array of shape (S, 4, 3), got {cp.shape}"
        )
    return cp, sh


def batch_metrics_per_polygon(
    control_points, shapes, *, domain: str = "nonnegative", cancel=None, accuracy="default"
) -> Mapping[str, np.ndarray]:
    """The columns of :func:`opah.batch_metrics` for curve s = (control_points[s] (4, 3),
    shapes[s] (3,)); ``control_points`` (S, 4, 3), ``shapes`` (S, 3). Same accuracy."""
    cp, sh = _rows(control_points, shapes)
    return _core.batch_metrics_per_polygon(
        cp, sh, check_domain(domain), cancel=cancel, accuracy=check_accuracy(accuracy)
    )


def batch_jerk_energy_per_polygon(control_points, shapes, *, domain: str = "nonnegative"):
    """(S,) ∫₀¹ ‖r‴‖² dt of each row (closed form; the bits of the metrics' ``jerk_energy``)."""
    cp, sh = _rows(control_points, shapes)
    return _core.batch_jerk_energy_per_polygon(cp, sh, check_domain(domain))


def batch_smoothness_per_polygon(
    control_points, shapes, *, domain: str = "nonnegative", cancel=None
) -> Mapping[str, np.ndarray]:
    """``arc_jerk`` and ``max_curvature`` (S,) of each row (see
    :func:`opah.curve.batch_smoothness`)."""
    cp, sh = _rows(control_points, shapes)
    return _core.batch_smoothness_per_polygon(cp, sh, check_domain(domain), cancel=cancel)


def batch_clearance_per_polygon(
    control_points,
    shapes,
    scene,
    tool_radius: float = 0.0,
    margin: float | None = None,
    *,
    tolerance=None,
    domain: str = "nonnegative",
    cancel=None,
) -> np.ndarray:
    """(S,) the clearance of each row, as :func:`opah.batch_clearance` (with a margin, a
    value ≥ margin is a certified pass; the default tolerance is 1e-9 × row s's polygon size)."""
    cp, sh = _rows(control_points, shapes)
    rho = positive(tool_radius, "tool_radius", allow_zero=True, distance=True)
    m = None if margin is None else positive(margin, "margin", allow_zero=True, distance=True)
    tol = None if tolerance is None else positive(tolerance, "tolerance")
    return _core.batch_clearance_per_polygon(
        cp, sh, as_scene(scene).core, check_domain(domain), rho, m, tol, cancel=cancel
    )
