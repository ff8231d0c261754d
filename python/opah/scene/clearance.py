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
from itertools import pairwise

import numpy as np

from .. import _core
from .._validate import as_array, cancel_token, positive
from ..curve.bezier import Curve, check_domain
from ..errors import OpahError
from .kinds import Obstacle
from .scene import as_scene

__all__ = [
    "ClearanceResult",
    "PathClearance",
    "batch_clearance",
    "check_obstacles",
    "clearance",
    "point_bound",
    "point_clearance",
    "polyline_clearance",
    "segment_clearance",
]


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


@dataclass(frozen=True)
class PathClearance:
    """The certified clearance of a multi-segment :class:`opah.Path`, per segment.

    Attributes:
        segments: one :class:`ClearanceResult` per segment, in order (``t`` is the
            segment's own parameter).
        distance: the least of the segments' distances (scene units).
        lower_bound: the least of their certified lower bounds.
        segment: the index of the segment that attains ``distance``.
    """

    segments: tuple[ClearanceResult, ...]

    @property
    def distance(self) -> float:
        return min(r.distance for r in self.segments)

    @property
    def lower_bound(self) -> float:
        return min(r.lower_bound for r in self.segments)

    @property
    def segment(self) -> int:
        return int(np.argmin([r.distance for r in self.segments]))

    @property
    def tolerance(self) -> float:
        return max(r.tolerance for r in self.segments)

    def is_valid(self, margin: float) -> bool:
        """Every segment's certified lower bound ≥ margin."""
        return self.lower_bound >= margin


def clearance(curve, scene, tool_radius: float = 0.0, *, tolerance=None):
    """The certified clearance of ``curve`` (or of every segment of a path) from ``scene``.

    Args:
        curve: an :class:`opah.Curve`, or an :class:`opah.Path` (then each segment is
            certified on its own and a :class:`PathClearance` is returned).
        scene: an :class:`opah.scene.Scene` (or an obstacle, a list of them, or an
            (n, 3) array of points).
        tool_radius: ρ ≥ 0, the radius of the ball swept along the curve.
        tolerance: absolute tolerance > 0; default 1e-9 × the polygon's size.

    Returns:
        A :class:`ClearanceResult` (a :class:`PathClearance` for a path).
    """
    from ..curve.path import Path  # curve.path imports curve.bezier, as this module does

    if isinstance(curve, Path):
        return PathClearance(
            tuple(clearance(s, scene, tool_radius, tolerance=tolerance) for s in curve.segments)
        )
    if not isinstance(curve, Curve):
        raise OpahError(
            f"curve: expected an opah.Curve or an opah.Path, got {type(curve).__name__}"
        )
    sc = as_scene(scene)
    rho = positive(tool_radius, "tool_radius", allow_zero=True, distance=True)
    # The core subtracts ρ: the distance to nearest, the lower bound rounded down.
    d, lo, t, p, ob, tol = _core.clearance(
        curve.control_points,
        np.asarray(curve.shape, dtype=np.float64),
        sc.core,
        curve.domain,
        _tolerance(tolerance),
        rho,
    )
    pt = np.asarray(p, dtype=np.float64)[: curve.dim]
    return ClearanceResult(
        distance=d,
        t=t,
        point=pt,
        obstacle_index=ob,
        lower_bound=lo,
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
        * value < m: the curve is not certified valid. The value is the clearance of an
          actual curve point (so the true clearance is ≤ value < m), or the lower end of a
          bracket narrower than the tolerance around m (true clearance ≤ value +
          tolerance), or, when the core's work cap stopped first, a certified lower bound
          only. A clearance within the tolerance above the margin may thus be reported
          invalid; one below the margin always is, even by less than an ulp (the test
          allows for its own rounding, a few ulps of the margin, the curve's and the
          scene's coordinates): never a false "clear".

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
        cancel=cancel_token(cancel),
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
    paper's 0.5. A clearance below the margin is never called clear; one within the
    tolerance above it may count as invalid.
    """
    margin = positive(margin, "margin", allow_zero=True, distance=True)
    v = batch_clearance(
        control_points, shapes, scene, tool_radius, margin, tolerance=tolerance, domain=domain
    )
    return v >= margin


def _line(a: np.ndarray, b: np.ndarray) -> Curve:
    # Inner control points at the thirds with λ = 0: r(t) = a + t (b − a) exactly, r'' ≡ 0,
    # so the certificate's chord bound is 0 and the clearance is the segment's own distance.
    return Curve(np.array([a, a + (b - a) / 3.0, a + 2.0 * (b - a) / 3.0, b]))


def segment_clearance(a, b, scene, tool_radius: float = 0.0, *, tolerance=None) -> ClearanceResult:
    """The certified clearance of the straight segment a–b ((3,) each, a ≠ b) from ``scene``.

    The segment is the linear curve a + t (b − a), t ∈ [0, 1]; see :func:`clearance`.

    Example:
        >>> from opah.scene import Sphere
        >>> r = segment_clearance([-1, 1, 0], [1, 1, 0], [Sphere([0, 0, 0], 0.5)])
        >>> round(r.distance, 12), round(r.t, 6)
        (0.5, 0.5)
    """
    pa, pb = as_array(a, "a"), as_array(b, "b")
    if pa.ndim != 1:
        raise OpahError(f"a: expected shape (3,), got {pa.shape}")
    if pb.shape != pa.shape:
        raise OpahError(f"b: expected the shape of a, {pa.shape}, got {pb.shape}")
    return clearance(_line(pa, pb), scene, tool_radius, tolerance=tolerance)


def polyline_clearance(points, scene, tool_radius: float = 0.0, *, tolerance=None) -> float:
    """The certified clearance (lower bound) of the polyline through ``points`` (n, 3), n ≥ 2.

    Each edge is measured exactly as by :func:`segment_clearance`; repeated points are
    skipped. Returns the least certified lower bound over the edges (scene units), so the
    true clearance of the polyline is never below it. Used to measure other planners' paths
    (OMPL's, as polylines) with the same exact distances as opah's curves.
    """
    pts = as_array(points, "points")
    if pts.ndim != 2 or pts.shape[0] < 2:
        raise OpahError(f"points: expected (n, 3) with n ≥ 2, got shape {pts.shape}")
    sc = as_scene(scene)
    best = np.inf
    for a, b in pairwise(pts):
        if np.array_equal(a, b):
            continue
        best = min(best, segment_clearance(a, b, sc, tool_radius, tolerance=tolerance).lower_bound)
    return float(best)


def point_clearance(point, scene, tool_radius: float = 0.0) -> float:
    """A certified lower bound of dist(point, scene) − tool_radius, within 1e-9 × scale of it.

    ``point`` is (3,). The certificate is that of the segment from the point to a point
    1e-10 × (1 + |point|) away, which contains it: the bound never exceeds the point's true
    clearance.
    """
    p = as_array(point, "point")
    rho = positive(tool_radius, "tool_radius", allow_zero=True, distance=True)
    if p.shape != (3,):
        raise OpahError(f"point: expected shape (3,), got {p.shape}")
    return point_bound(p, as_scene(scene).core) - rho


def point_bound(p: np.ndarray, scene: _core.SceneCore) -> float:
    """:func:`point_clearance` without a tool, for values already checked: ``p`` (3,)
    float64 finite, ``scene`` a scene's core (``Scene.core``); the core's
    ``_core.point_bound``."""
    return _core.point_bound(p, scene)
