"""Geometric metrics that compare curves of any polygon or family: arc-length jerk and max κ.

The paper's jerk O_J = ∫‖r‴(u)‖² du and ∫κ² du are integrals over the curve parameter u,
so they change when the same geometric curve is traversed at a different speed (a straight
segment run unevenly has O_J > 0). These two do not:

* J = ∫ ‖d³r/ds³‖² ds over the arc length s (= ∫ κ_s² + κ⁴ + κ²τ² ds), length⁻³;
* max κ over t ∈ [0, 1], length⁻¹.

Accuracy (docs/accuracy.md): J to 1e-8 relative requested (adaptive Gauss–Kronrod), max κ to
about 1e-10 relative (a 97-point grid dense at the ends, every local maximum refined by
golden-section search).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from .. import _core
from .._validate import as_array, cancel_token
from ..errors import OpahError
from .shape import DOMAINS

#: The columns of :func:`batch_smoothness`: ("arc_jerk", "max_curvature"), as the core names them.
SMOOTHNESS: tuple[str, ...] = tuple(_core.SMOOTHNESS_NAMES)


def batch_smoothness(
    control_points, shapes, *, domain: str = "nonnegative", cancel=None
) -> Mapping[str, np.ndarray]:
    """J and max κ of every curve r(·; λ_s) on one polygon, in parallel, GIL released.

    Args:
        control_points: (4, 3) or (4, 2) float64.
        shapes: (S, 3) float64 (or one λ, (3,)), each inside ``domain``.
        domain: as for :class:`opah.Curve`.
        cancel: optional :class:`opah.CancelToken`.

    Returns:
        ``{"arc_jerk": (S,), "max_curvature": (S,)}`` float64, in the control points'
        units (J in length⁻³, κ in length⁻¹). A polygon whose points are collinear (to 1e-12
        relative) gives 0 and 0 exactly: its every curve is a segment. A curve that stops
        at an end (speed exactly 0 there, e.g. λ3 = 3) gives +inf for both: a cusp.
        Bitwise the same for any number of threads.

    >>> import numpy as np
    >>> cp = np.array([[0.0, 0, 0], [1, 1, 0], [2, 1, 0], [3, 0, 0]])
    >>> m = batch_smoothness(cp, np.zeros((1, 3)))
    >>> bool(m["arc_jerk"][0] > 0 and m["max_curvature"][0] > 0)
    True
    >>> straight = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]])
    >>> float(batch_smoothness(straight, np.zeros((1, 3)))["max_curvature"][0])
    0.0
    """
    if domain not in DOMAINS:
        raise OpahError(f"domain: unknown domain {domain!r}; expected one of {DOMAINS}")
    cp = as_array(control_points, "control_points")
    sh = as_array(shapes, "shapes")
    if sh.ndim == 1 and sh.shape == (3,):
        sh = sh[None, :]
    return _core.batch_smoothness(cp, sh, domain, cancel=cancel_token(cancel))
