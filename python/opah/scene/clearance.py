"""Certified clearance between curves and a scene of obstacles (docs/design.md §4, paper Algorithm 3).

The clearance of a curve is min over t ∈ [0, 1] of the distance from r(t) to the scene,
minus the tool (end-effector ball) radius ρ; it is ≤ 0 when the curve (or the tool) enters
an obstacle. It is computed by subdivision with certified bounds, not by sampling:

* on a piece [a, b] the curve lies within δ of its chord r(a)–r(b), δ the smaller of the
  deviation of the piece's degree-4 Bernstein control points from the chord and
  (h²/8)·max||r''|| (max||r''|| bounded by the Bernstein coefficients of r''), so
  dist(chord, obstacle) − δ is a lower bound on the piece and the distance of an actual
  curve point an upper bound;
* pieces are split only while their lower bound is below the running minimum minus the
  tolerance (or, with a margin, while they straddle the margin).

Tolerance: absolute, default ``1e-9 ×`` the polygon's size (the largest distance between
two control points). The reported ``distance`` is the distance of the actual curve point
``point = r(t)``, so it is never below the true clearance, and it is never above the true
clearance plus the tolerance. Every obstacle is measured in closed form (points, spheres,
capsules: point/segment distances; boxes: a piecewise-quadratic minimisation; hulls and
meshes: exact segment–triangle distances on the triangles parry's hierarchy selects), so the
bounds hold up to rounding, covered by a slack of 64 ε × the coefficients' size added to δ.
A curve that starts inside a closed mesh or a hull is at distance 0; otherwise entering one
means crossing its surface, which the surface distance sees.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _core
from .._validate import as_array, positive
from ..curve.bezier import Curve, check_domain
from ..errors import OpahError
from .kinds import Obstacle
from .scene import as_scene

__all__ = ["ClearanceResult", "batch_clearance", "check_obstacles", "clearance"]


@dataclass(frozen=True)
class ClearanceResult:
    """The certified clearance of one curve.

    Attributes:
        distance: min over t of dist(r(t), scene) − tool_radius (scene units); within
            ``tolerance`` above the truth, never below it. +inf for an empty scene.
        t: the parameter of the nearest curve point found.
        point: r(t), shape (d,) with d the curve's dimension.
        obstacle_index: the index in the scene of the nearest obstacle (None if empty).
        lower_bound: a certified lower bound of the clearance (distance − lower_bound ≤
            tolerance).
        tolerance: the absolute tolerance used.
        obstacle: the nearest obstacle itself (None if the scene is empty).
    """

    distance: float
    t: float
    point: np.ndarray
    obstacle_index: int | None
    lower_bound: float
    tolerance: float
    obstacle: Obstacle | None = None

    def is_valid(self, margin: float) -> bool:
        """Paper Algorithm 3: clearance ≥ margin (decided on the certified lower bound)."""
        return self.lower_bound >= margin


def _tolerance(tolerance):
    return None if tolerance is None else positive(tolerance, "tolerance")


def clearance(curve: Curve, scene, tool_radius: float = 0.0, *, tolerance=None) -> ClearanceResult:
    """The certified clearance of ``curve`` from ``scene``.

    Args:
        curve: an :class:`opah.Curve`.
        scene: an :class:`opah.scene.Scene` (or an obstacle, a list of them, or an
            (n, 3) array of points).
        tool_radius: ρ ≥ 0, the radius of the ball swept along the curve.
        tolerance: absolute tolerance > 0; default 1e-9 × the polygon's size.

    Returns:
        A :class:`ClearanceResult`.
    """
    if not isinstance(curve, Curve):
        raise OpahError(f"curve: expected an opah.Curve, got {type(curve).__name__}")
    sc = as_scene(scene)
    rho = positive(tool_radius, "tool_radius", allow_zero=True, distance=True)
    d, lo, t, p, ob, tol = _core.clearance(
        curve.control_points,
        np.asarray(curve.shape, dtype=np.float64),
        sc.core,
        curve.domain,
        _tolerance(tolerance),
    )
    pt = np.asarray(p, dtype=np.float64)[: curve.dim]
    return ClearanceResult(
        distance=d - rho,
        t=t,
        point=pt,
        obstacle_index=ob,
        lower_bound=lo - rho,
        tolerance=tol,
        obstacle=None if ob is None else sc[ob],
    )


def batch_clearance(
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
    """The clearance of every curve r(·; λ_s) on one polygon, in parallel, GIL released.

    Args:
        control_points: (4, 3) float64 (or (4, 2) with z = 0).
        shapes: (S, 3) float64, one λ per row, each inside ``domain``.
        scene: a :class:`Scene` (or anything :func:`clearance` accepts).
        tool_radius: ρ ≥ 0.
        margin: None, or the clearance a valid curve needs (≥ 0).
        tolerance: absolute tolerance > 0; default 1e-9 × the polygon's size.
        domain: as for :class:`opah.Curve`.
        cancel: optional :class:`opah.CancelToken`; once cancelled (from any thread), the
            call raises :class:`opah.errors.Cancelled` within a few hundred samples.

    Returns:
        (S,) float64. Without a margin: the certified clearance of each curve (as
        :attr:`ClearanceResult.distance`). With a margin m, each sample stops once decided:

        * value ≥ m: the curve is certified valid, and the value is a certified *lower
          bound* of its clearance (≤ the true clearance, often well below it);
        * value < m: the curve is invalid, and the value is the clearance of an actual
          curve point (so the true clearance is ≤ value < m), or — only when the true
          clearance lies within the tolerance of m — the lower end of a bracket narrower
          than the tolerance (true clearance ≤ value + tolerance). Clearances within the
          tolerance of the margin are thus reported invalid: never a false "clear".

        ``value >= margin`` is therefore exactly the validity test (see
        :func:`check_obstacles`). Results are the same for any number of threads.
    """
    cp = as_array(control_points, "control_points")
    sh = as_array(shapes, "shapes")
    if sh.ndim == 1 and sh.shape == (3,):
        sh = sh[None, :]
    rho = positive(tool_radius, "tool_radius", allow_zero=True, distance=True)
    m = None if margin is None else positive(margin, "margin", allow_zero=True, distance=True)
    return _core.batch_clearance(
        cp,
        sh,
        as_scene(scene).core,
        check_domain(domain),
        rho,
        m,
        _tolerance(tolerance),
        cancel=cancel,
    )


def check_obstacles(
    control_points,
    shapes,
    scene,
    margin: float = 0.5,
    tool_radius: float = 0.0,
    *,
    tolerance=None,
    domain: str = "nonnegative",
) -> np.ndarray:
    """Paper Algorithm 3 (CheckObstacle): (S,) bool, True where clearance ≥ ``margin``.

    Every obstacle of the scene counts, including those that are the polygon's own inner
    control points P1, P2 (the paper's candidate polygons are built from obstacles, and a
    curve passing within the margin of them is invalid). The margin defaults to the
    paper's 0.5. A clearance within the tolerance of the margin counts as invalid.
    """
    margin = positive(margin, "margin", allow_zero=True, distance=True)
    v = batch_clearance(
        control_points, shapes, scene, tool_radius, margin, tolerance=tolerance, domain=domain
    )
    return v >= margin
