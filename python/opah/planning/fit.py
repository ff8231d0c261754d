"""Fitting shape-parameter cubics to a route or through via points, each segment certified.

Two constructions, both G2 at every join by construction (the curvature is 0 on both sides of
every join), found from the end conditions of the basis (docs/design.md §1):

* r'(0) = (3 + λ1)(P1 − P0) and r''(0) = (6 + 3λ2)(P2 − P1) − (6 + 6λ1)(P1 − P0), so the
  curvature at t = 0 is 0 when λ2 = −2 (whatever the points);
* at t = 1 the curvature is 0 when P1, P2, P3 are collinear (then r'(1) ∥ r''(1)).

**Around a route** (a polyline from OMPL, every edge certified clear): one segment per corner
C_j, from A_j on the edge before it to B_j on the edge after it, control points
(A_j, C_j, B_j + β (C_j − B_j), B_j) and λ = (λ1, −2, λ3). Its end tangents are the edge
directions, so it meets its neighbours (the next corner's segment at the shared edge midpoint,
or a straight piece along the edge) with one tangent and zero curvature. Moving A_j and B_j
towards C_j keeps the segment inside the triangle A_j C_j B_j (the basis is ≥ 0 for these λ),
so once they are within the route's slack of C_j the segment is certified clear by geometry;
the fit tries the longest blends first and certifies each choice with :func:`opah.clearance`.

**Through via points** V_0 = start, V_1..V_{k−1} = the scenario's ``via``, V_k = goal: segment
i is (V_i, V_i + a_i T_i, V_{i+1} − b_i T_{i+1}, V_{i+1}) with λ2 = −2 and T_{i+1} the direction
from P1 to V_{i+1}, so P1, P2, P3 are collinear (zero end curvature) and T_{i+1} is also the
start tangent of segment i+1. When no handle length clears a leg this way, the leg is tried
with the bisector tangents of the polygon of via points and λ = 0 (G1 only there).

Every segment returned has a certified clearance ≥ margin + tool radius.

The fit works on values already checked (the scenario's scene, the route's float64 points):
a candidate is a :class:`Segment`, the core's curve of its control points and λ, certified
with the core's clearance directly; only the segments kept become :class:`opah.Curve` s. The
public functions (:func:`fit_route`, :func:`fit_vias`) take a
:class:`opah.scene.Scene` and return curves; the ``*_segments`` functions take the scene's
core and return segments, for :func:`opah.planning.route.route_plan`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from .. import _core
from ..curve.bezier import Curve
from ..curve.path import Path
from ..errors import OpahError
from ..scene.scene import Scene

__all__ = [
    "FitError",
    "Segment",
    "arc_curvature_energy",
    "fit_route",
    "fit_vias",
    "line_segment",
    "route_segments",
    "via_segments",
]

# Gauss–Legendre nodes on [0, 1] for ranking the candidate blends by ∫κ² ds.
_NODES, _WEIGHTS = np.polynomial.legendre.leggauss(48)
_NODES, _WEIGHTS = (_NODES + 1.0) / 2.0, _WEIGHTS / 2.0

# Tried in order for each corner: how far along its edges the blend starts and ends (a
# fraction of the most it may take), and where the third control point sits.
_REACH = (1.0, 0.7, 0.5, 0.35, 0.25, 0.15, 0.1)
_BETA = (0.25, 0.5, 0.75, 1.0)
# (λ1, λ3) of a blend: λ1 > 0 leaves along the edge faster, λ3 < 0 (towards −1) arrives so.
_ENDS = ((0.0, 0.0), (0.75, 0.0), (0.0, -0.75), (0.75, -0.75))
# How far beyond the corner a blend at the path's start or goal may put its control point.
_BULGE = (0.15, 0.3, 0.6)
# How many clearing reach pairs are compared before the smoothest is kept.
_LEVELS = 3
# Handle lengths through via points, as fractions of the leg's chord.
_HANDLES = (1 / 3, 0.25, 0.15, 0.08, 0.04)


class FitError(OpahError):
    """No certified segment was found for a leg (the message names it)."""


#: The λ domain of every segment (the blends' λ2 = −2 is its edge).
DOMAIN = "nonnegative"


@dataclass(frozen=True)
class Segment:
    """A candidate segment: its control points (4, 3) float64, λ, and the core's curve of them.

    Built by :meth:`of`, which hands the values to the core (it checks them: finite, λ in the
    "nonnegative" domain, P0 ≠ P3); nothing else checks them again.
    """

    control_points: np.ndarray
    shape: tuple[float, float, float]
    core: _core.CurveCore

    @classmethod
    def of(cls, control_points: np.ndarray, shape=(0.0, 0.0, 0.0)) -> Segment:
        """``control_points``: (4, 3) C-contiguous float64; ``shape``: 3 numbers."""
        lam = np.asarray(shape, dtype=np.float64)
        core = _core.CurveCore(control_points, lam, DOMAIN)
        return cls(control_points, (float(lam[0]), float(lam[1]), float(lam[2])), core)

    def bound(self, scene: _core.SceneCore) -> float:
        """The certified lower bound of the segment's distance to ``scene`` (the core's
        clearance, as :func:`opah.clearance` computes it)."""
        lam = np.asarray(self.shape, dtype=np.float64)
        return _core.clearance(self.control_points, lam, scene, DOMAIN, None)[1]

    def energy(self) -> float:
        """∫ κ² ds, as :func:`arc_curvature_energy`."""
        speed = np.linalg.norm(self.core.derivative(_NODES, 1), axis=1)
        kappa = self.core.curvature(_NODES)
        return float(np.sum(_WEIGHTS * kappa**2 * speed))

    def length(self) -> float:
        return float(self.core.length())

    def curve(self) -> Curve:
        """The :class:`opah.Curve` of the segment (its core curve, not built again)."""
        return Curve.of_core(self.core, self.control_points, self.shape, DOMAIN)


def arc_curvature_energy(curve: Curve) -> float:
    """∫ κ² ds over the curve (1/length units), 48-point Gauss–Legendre (a ranking value).

    For the polynomial curves here the integrand is smooth; 48 nodes give about 8 digits on
    the blends the fit builds, enough to rank them.
    """
    speed = np.linalg.norm(curve.derivative(_NODES), axis=1)
    kappa = curve.curvature(_NODES)
    return float(np.sum(_WEIGHTS * kappa**2 * speed))


@dataclass(frozen=True)
class _Need:
    scene: _core.SceneCore
    clearance: float  # margin + tool radius

    def clears(self, seg: Segment) -> bool:
        return seg.bound(self.scene) >= self.clearance


def line_points(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(4, 3) the control points of the straight segment a–b (inner points at the thirds)."""
    return np.array([a, a + (b - a) / 3.0, a + 2.0 * (b - a) / 3.0, b])


def _line(a: np.ndarray, b: np.ndarray) -> Segment:
    return Segment.of(line_points(a, b))


def line_segment(a: np.ndarray, b: np.ndarray) -> Curve:
    """The straight segment a–b as a shape-parameter cubic (inner points at the thirds, λ = 0)."""
    return Curve(line_points(a, b))


def _corner(a: np.ndarray, c: np.ndarray, b: np.ndarray, beta: float, ends=(0.0, 0.0)) -> Segment:
    return Segment.of(np.array([a, c, b + beta * (c - b), b]), (ends[0], -2.0, ends[1]))


def _bulges(a, c, b, start_free: bool, end_free: bool) -> list[Segment]:
    """Blends that pass closer to c, possible where the path's start or goal is an end.

    At the start no tangent is prescribed, so P1 may move beyond c along the line of the next
    edge (P1, P2, P3 stay collinear: zero end curvature); at the goal P2 may move beyond c
    along the line of the previous edge (P0, P1, P2 collinear: zero start curvature).
    """
    out = []
    for g in _BULGE:
        if start_free:
            p1 = c + g * (c - b)
            out += [
                Segment.of(np.array([a, p1, b + beta * (p1 - b), b]), (e[0], -2.0, e[1]))
                for beta in _BETA
                for e in _ENDS
            ]
        if end_free:
            p2 = c + g * (c - a)
            out += [Segment.of(np.array([a, c, p2, b]), (e[0], -2.0, e[1])) for e in _ENDS]
    return out


def _best_corner(
    a_max,
    c,
    b_max,
    need: _Need,
    slack: float,
    start_free: bool = False,
    end_free: bool = False,
    deadline: float | None = None,
) -> tuple[Segment, float]:
    """The smoothest certified blend at corner c (least ∫κ² ds among the first few reach
    pairs that clear; once ``deadline``, a ``time.perf_counter()`` value, has passed, one
    blend per reach pair and the first that clears), and the larger reach fraction used. ``start_free``/``end_free``: a_max is the
    path's start / b_max its goal, where no tangent is prescribed."""
    da, db = np.linalg.norm(a_max - c), np.linalg.norm(b_max - c)
    reaches = list(_REACH)
    # Geometry guarantees the last one: its triangle lies within the slack of c.
    guaranteed = 0.9 * slack / max(da, db)
    while reaches[-1] > guaranteed:
        reaches.append(reaches[-1] / 2.0)
    # Reach on the two sides chosen separately, the longest blends first.
    pairs = sorted(
        ((fa, fb) for fa in reaches for fb in reaches),
        key=lambda p: (-(p[0] + p[1]), -min(p)),
    )
    found: list[tuple[Segment, float]] = []
    levels = 0
    for fa, fb in pairs:
        a = a_max if fa == 1.0 else c + fa * (a_max - c)
        b = b_max if fb == 1.0 else c + fb * (b_max - c)
        if deadline is not None and time.perf_counter() > deadline:
            # Out of time: one blend per reach pair, the longest that clears is kept.
            options = [_corner(a, c, b, 0.5)]
        else:
            options = [_corner(a, c, b, beta, ends) for beta in _BETA for ends in _ENDS]
            options += _bulges(a, c, b, start_free and fa == 1.0, end_free and fb == 1.0)
        level = [(cv, max(fa, fb)) for cv in options if need.clears(cv)]
        if level:
            found += level
            levels += 1
            if levels == _LEVELS or (deadline is not None and time.perf_counter() > deadline):
                break
        elif fa == fb == reaches[-1]:
            break
    if found:
        return min(found, key=lambda x: x[0].energy())
    raise FitError(
        f"route: no certified blend at the corner ({c[0]:.6g}, {c[1]:.6g}, {c[2]:.6g}) of the route"
    )


def fit_route(points, scene: Scene, clearance_needed: float, slack: float) -> Path:
    """A G2 path of shape-parameter cubics along the route ``points`` (n, 3).

    :func:`route_segments` on ``scene``'s core, as a :class:`opah.Path`.

    Args:
        points: (n, 3) the route's vertices, n ≥ 2; every edge must keep
            ``clearance_needed + slack`` from the scene (OMPL's route, with the slack).
        scene: the obstacles.
        clearance_needed: margin + tool radius, what every segment is certified to keep.
        slack: > 0, how much more than that the route's edges keep.

    Returns:
        A :class:`opah.Path`: one blend per corner, straight pieces where the blends do
        not reach each other (a route without corners is one straight segment).
    """
    pts = np.asarray(points, dtype=np.float64)
    segs = route_segments(pts, scene.core, float(clearance_needed), slack)
    return Path([s.curve() for s in segs])


def route_segments(
    pts: np.ndarray,
    scene: _core.SceneCore,
    clearance_needed: float,
    slack: float,
    deadline: float | None = None,
) -> list[Segment]:
    """The segments of :func:`fit_route` for the route ``pts`` (n, 3) float64 and the scene's
    core ``scene``; past ``deadline`` (a ``time.perf_counter()`` value) each corner tries one
    blend per reach pair, the longest first, and keeps the first that clears (a time
    budget's fit)."""
    keep = [0] + [i for i in range(1, len(pts)) if not np.array_equal(pts[i], pts[i - 1])]
    pts = pts[keep]
    need = _Need(scene, clearance_needed)
    n = len(pts)
    if n == 2:
        seg = _line(pts[0], pts[1])
        if not need.clears(seg):
            raise FitError("route: the straight route does not clear the obstacles")
        return [seg]
    # Joins on interior edges are their midpoints (one array each, shared bit for bit by
    # the two blends that meet there); the first and last edges are taken whole.
    mids = [None] + [(pts[j] + pts[j + 1]) / 2.0 for j in range(1, n - 2)] + [None]
    segments: list[Segment] = []
    cursor = pts[0]
    for j in range(1, n - 1):
        a_max = pts[0] if j == 1 else mids[j - 1]
        b_max = pts[-1] if j == n - 2 else mids[j]
        blend, _reach = _best_corner(
            a_max,
            pts[j],
            b_max,
            need,
            slack,
            start_free=j == 1,
            end_free=j == n - 2,
            deadline=deadline,
        )
        a = blend.control_points[0]
        if not np.array_equal(a, cursor):
            piece = _line(cursor, a)
            if not need.clears(piece):
                raise FitError("route: a straight piece of the route does not clear the obstacles")
            segments.append(piece)
        segments.append(blend)
        cursor = blend.control_points[-1]
    if not np.array_equal(cursor, pts[-1]):
        piece = _line(cursor, pts[-1])
        if not need.clears(piece):
            raise FitError("route: a straight piece of the route does not clear the obstacles")
        segments.append(piece)
    return segments


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def fit_vias(points, scene: Scene, clearance_needed: float) -> Path:
    """A path of shape-parameter cubics through ``points`` (k + 1, 3): start, vias, goal.

    Each leg is first tried G2 (zero curvature at both ends, its end tangent carried into the
    next leg) with the handle lengths of ``_HANDLES`` (fractions of the leg's chord), the
    smoothest certified one kept; a leg for which none clears is tried with the bisector
    tangent of the via polygon and λ = 0 (a G1 join). Raises :class:`FitError` naming the leg
    when nothing clears. :func:`via_segments` on ``scene``'s core, as a :class:`opah.Path`.
    """
    pts = np.asarray(points, dtype=np.float64)
    return Path([s.curve() for s in via_segments(pts, scene.core, float(clearance_needed))])


def via_segments(pts: np.ndarray, scene: _core.SceneCore, clearance_needed: float) -> list[Segment]:
    """The segments of :func:`fit_vias` through ``pts`` (k + 1, 3) float64, for the scene's
    core ``scene``."""
    need = _Need(scene, clearance_needed)
    k = len(pts) - 1
    for i in range(k):
        if np.array_equal(pts[i], pts[i + 1]):
            raise FitError(f"via: leg {i} starts and ends at the same point {pts[i].tolist()}")
    chords = [_unit(pts[i + 1] - pts[i]) for i in range(k)]
    bisector = [chords[0]] + [_unit(chords[i - 1] + chords[i]) for i in range(1, k)] + [chords[-1]]
    tangent = chords[0]
    segments: list[Segment] = []
    for i in range(k):
        p, q = pts[i], pts[i + 1]
        span = float(np.linalg.norm(q - p))
        options = []
        for h in _HANDLES:
            if i == 0 and k > 1:
                # The start tangent is free: aim the first leg so that it reaches V_1 along
                # the bisector there, as a via path is expected to pass it.
                p2 = q - h * span * bisector[1]
                p1 = q - 2.0 * h * span * bisector[1]
                if np.dot(p1 - p, q - p) <= 0.0:
                    continue
            else:
                p1 = p + h * span * tangent
                p2 = q - h * span * _unit(q - p1)
            options.append(Segment.of(np.array([p, p1, p2, q]), (0.0, -2.0, 0.0)))
        clear = [c for c in options if need.clears(c)]
        if not clear:
            # G1 fallback: the bisector at the far end, λ = 0.
            end = bisector[i + 1]
            if np.dot(end, q - p) <= 0:
                end = chords[i]
            for h in _HANDLES:
                c = Segment.of(np.array([p, p + h * span * tangent, q - h * span * end, q]))
                if need.clears(c):
                    clear = [c]
                    break
        if not clear:
            where = "the goal" if i == k - 1 else f"via[{i}]"
            start = "the start" if i == 0 else f"via[{i - 1}]"
            raise FitError(
                f"via: no certified segment from {start} to {where} (leg {i}); move the via "
                "points further from the obstacles or add one between them"
            )
        best = min(clear, key=Segment.energy)
        segments.append(best)
        cp = best.control_points
        tangent = _unit(cp[3] - cp[2])
    return segments
