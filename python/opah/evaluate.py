"""One batch over many λ on one polygon: the metrics and, with a scene, the clearance.

It joins the curve (metrics) and the scene (clearance), as the core's ``evaluate`` does, so
neither of the two packages imports the other.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from . import _core
from ._validate import as_array, cancel_token, positive
from .curve.bezier import check_accuracy, check_domain
from .errors import OpahError
from .scene.scene import as_scene

__all__ = ["batch_metrics"]


def batch_metrics(
    control_points,
    shapes,
    *,
    domain: str = "nonnegative",
    scene=None,
    margin: float | None = None,
    tool_radius: float = 0.0,
    tolerance=None,
    cancel=None,
    accuracy: str = "default",
) -> Mapping[str, np.ndarray]:
    """Metrics of every curve r(·; λ_s) on one polygon, in parallel, GIL released.

    Args:
        control_points: (4, 3) or (4, 2) float64.
        shapes: (S, 3) float64, one λ per row, each inside ``domain``.
        domain: as for :class:`Curve`.
        scene: optional obstacles (an :class:`opah.scene.Scene`, or anything
            :func:`opah.clearance` accepts): adds the ``clearance`` column.
        margin: with a scene, the clearance a valid curve needs: adds ``valid`` and lets
            each sample stop once decided (see :func:`opah.batch_clearance`).
        tool_radius: ρ ≥ 0, subtracted from every distance.
        tolerance: absolute clearance tolerance; default 1e-9 × the polygon's size.
        cancel: optional :class:`opah.CancelToken`; once cancelled (from any thread), the
            call raises :class:`opah.errors.Cancelled` within a few hundred samples.
        accuracy: ``"default"`` (length to 1e-11 relative; ∫κ², ∫κ and O_d to 1e-8; ∫|τ|
            to 1e-6 requested) or ``"fast"`` (every integral to 1e-6 relative requested, for
            ranking; about 1.2× faster on the paper's Example 1). See docs/accuracy.md for
            the error control and the measured errors of both.

    Returns:
        A dict of (S,) float64 arrays, all integrals over the curve parameter u ∈ [0, 1]:
        ``length`` (∫||r'||, 1e-11 relative requested, ≤ 1e-10 tested), ``curvature_energy``
        (∫κ²), ``jerk_energy`` (∫||r'''||², exact), ``mean_curvature`` (∫κ),
        ``mean_abs_torsion`` (∫|τ|, split at the sign changes of τ), ``distance_objective``
        (∫Σ_i ||r - P_i||, the paper's O_d). With a scene also ``clearance`` (as
        :func:`opah.batch_clearance`) and, with a margin, ``valid`` (bool, clearance ≥
        margin). Memory is O(S); the result is bitwise the same for any number of threads.
    """
    acc = check_accuracy(accuracy)
    cp = as_array(control_points, "control_points")
    sh = as_array(shapes, "shapes")
    if sh.ndim == 1 and sh.shape == (3,):
        sh = sh[None, :]
    if scene is None:
        if margin is not None:
            raise OpahError("margin: needs a scene")
        return _core.batch_metrics(
            cp, sh, check_domain(domain), cancel=cancel_token(cancel), accuracy=acc
        )
    rho = positive(tool_radius, "tool_radius", allow_zero=True, distance=True)
    m = None if margin is None else positive(margin, "margin", allow_zero=True, distance=True)
    tol = None if tolerance is None else positive(tolerance, "tolerance")
    return _core.batch_metrics(
        cp,
        sh,
        check_domain(domain),
        as_scene(scene).core,
        rho,
        m,
        tol,
        cancel=cancel_token(cancel),
        accuracy=acc,
    )
