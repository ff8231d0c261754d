"""A collision-free polyline from start to goal in R³, found by OMPL (``pip install 'opah[route]'``).

OMPL (the Open Motion Planning Library, PyPI ``ompl`` ≥ 2, nanobind bindings) plans in a
:class:`ompl.base.RealVectorStateSpace` of dimension 3 bounded by the scene's bounding box
(grown by a fifth of its diagonal on every side). Its checks are opah's exact distances:

* a state is valid when :func:`opah.scene.clearance.point_clearance` ≥ the required clearance;
* a motion (a straight edge) is valid when the certified clearance of the whole segment
  (:func:`opah.scene.clearance.segment_clearance`) is ≥ it — not a check at sampled points.

The first solution is shortened with ``PathSimplifier.simplifyMax``, which uses the same
motion check, so every edge of the returned polyline is certified clear.
"""

from __future__ import annotations

import logging
import math
import time

import numpy as np

from .._validate import as_array
from ..errors import OpahError
from ..scene.clearance import point_bound
from ..scene.kinds import Box, Capsule, ConvexHull, Mesh, Point, PointCloud, Sphere
from ..scene.scene import Scene, as_scene
from .fit import Segment, line_points

log = logging.getLogger(__name__)

__all__ = [
    "PLANNERS",
    "RouteNotFound",
    "find_route",
    "route_available",
    "route_vertices",
    "scene_bounds",
]

#: The OMPL planners :func:`find_route` can use, by the names opah gives them.
PLANNERS = ("rrtconnect", "bitstar")

INSTALL_HINT = "pip install 'opah[route]'"


class RouteNotFound(OpahError):
    """OMPL found no route within the time budget (the plan is infeasible: exit 2)."""


def _ompl():
    try:
        from ompl import base as ob
        from ompl import geometric as og
        from ompl import util as ou
    except ImportError:
        raise OpahError(
            "route: this scene needs a route around its obstacles (no single segment and no via "
            f"points given), found by OMPL, which is not installed: {INSTALL_HINT}"
        ) from None
    return ob, og, ou


def route_available() -> bool:
    """True when OMPL's Python bindings can be imported."""
    try:
        _ompl()
    except OpahError:
        return False
    return True


def _extent(ob) -> np.ndarray:
    """(2, 3) an axis-aligned box containing the obstacle."""
    if isinstance(ob, Point):
        p = np.asarray(ob.at, float)
        return np.stack([p, p])
    if isinstance(ob, Sphere):
        c, r = np.asarray(ob.center, float), float(ob.radius)
        return np.stack([c - r, c + r])
    if isinstance(ob, Box):
        c, h = np.asarray(ob.center, float), np.asarray(ob.half_extents, float)
        rot = getattr(ob, "rotation", None)
        # The rotated box's extent along each world axis: Σ_k |R_ik| h_k.
        half = h if rot is None else np.abs(np.asarray(rot, float)) @ h
        return np.stack([c - half, c + half])
    if isinstance(ob, Capsule):
        ends = np.stack([np.asarray(ob.a, float), np.asarray(ob.b, float)])
        r = float(ob.radius)
        return np.stack([ends.min(0) - r, ends.max(0) + r])
    if isinstance(ob, ConvexHull):
        pts = np.asarray(ob.points, float)
    elif isinstance(ob, Mesh):
        pts = np.asarray(ob.vertices, float)
    elif isinstance(ob, PointCloud):
        pts = np.asarray(ob.points, float)
    else:  # pragma: no cover - every obstacle type is listed above
        raise OpahError(f"obstacles: no extent for {type(ob).__name__}")
    return np.stack([pts.min(0), pts.max(0)])


def scene_bounds(scene: Scene, start, goal, grow: float = 0.2) -> np.ndarray:
    """(2, 3) the box OMPL samples in: start, goal and every obstacle, grown by ``grow`` × its
    diagonal on each side."""
    boxes = [np.stack([np.asarray(start, float), np.asarray(goal, float)])]
    boxes += [_extent(ob) for ob in scene]
    allp = np.concatenate(boxes)
    lo, hi = allp.min(0), allp.max(0)
    pad = grow * float(np.linalg.norm(hi - lo))
    return np.stack([lo - pad, hi + pad])


def find_route(
    scene: Scene,
    start,
    goal,
    clearance: float,
    *,
    time_budget: float = 1.0,
    seed: int = 0,
    planner: str = "rrtconnect",
    simplify: bool = True,
    bounds=None,
) -> np.ndarray:
    """A polyline from ``start`` to ``goal`` whose every edge keeps ``clearance`` from ``scene``.

    Args:
        scene: the obstacles.
        start, goal: (3,) each, scene units.
        clearance: the distance every edge keeps (margin + tool radius, plus any slack).
        time_budget: seconds OMPL may plan (> 0); simplification comes on top.
        seed: OMPL's random seed (``ompl.util.RNG.setSeed``, once per process: OMPL keeps
            one seed for the process, so a second route in the same process draws from
            where the first left off, and only the first is reproducible across runs).
        planner: "rrtconnect" (default; stops at its first solution) or "bitstar" (BIT*,
            improves its solution until the budget is spent).
        simplify: shorten with ``PathSimplifier.simplifyMax`` (same exact checks).
        bounds: (2, 3) sampling box; default :func:`scene_bounds`.

    Returns:
        (n, 3) float64 vertices, n ≥ 2, first = start, last = goal.

    Raises:
        OpahError naming ``opah[route]`` when OMPL is not installed; :class:`RouteNotFound`
        when OMPL finds no exact solution within the budget.
    """
    _ompl()  # first: without OMPL, the message names opah[route]
    if planner not in PLANNERS:
        raise OpahError(f"planner: expected one of {PLANNERS}, got {planner!r}")
    if not (
        isinstance(time_budget, (int, float)) and math.isfinite(time_budget) and time_budget > 0
    ):
        raise OpahError(f"time_budget: expected seconds > 0, got {time_budget!r}")
    a = as_array(start, "start")
    b = as_array(goal, "goal")
    for name, v in (("start", a), ("goal", b)):
        if v.shape != (3,) or not np.isfinite(v).all():
            raise OpahError(f"{name}: expected 3 finite numbers, got {v.tolist()}")
    box = None if bounds is None else np.asarray(bounds, dtype=np.float64)
    return route_vertices(
        as_scene(scene),
        a,
        b,
        float(clearance),
        time_budget=float(time_budget),
        seed=seed,
        planner=planner,
        simplify=simplify,
        bounds=box,
    )


def route_vertices(
    scene: Scene,
    a: np.ndarray,
    b: np.ndarray,
    need: float,
    *,
    time_budget: float,
    seed: int,
    planner: str,
    simplify: bool = True,
    bounds: np.ndarray | None = None,
) -> np.ndarray:
    """:func:`find_route` for values already checked (a validated scene, start ``a`` and
    goal ``b`` (3,) float64, ``need`` the clearance, a known planner and a budget > 0)."""
    ob, og, ou = _ompl()
    box = scene_bounds(scene, a, b) if bounds is None else bounds
    core = scene.core
    ou.setLogLevel(ou.LOG_NONE)
    _seed(ou, seed)

    space = ob.RealVectorStateSpace(3)
    rb = ob.RealVectorBounds(3)
    for i in range(3):
        rb.setLow(i, float(box[0, i]))
        rb.setHigh(i, float(box[1, i]))
    space.setBounds(rb)
    ss = og.SimpleSetup(space)
    si = ss.getSpaceInformation()
    counts = {"states": 0, "motions": 0}

    def valid(state) -> bool:
        counts["states"] += 1
        return point_bound(np.array([state[0], state[1], state[2]]), core) >= need

    class ExactMotion(ob.MotionValidator):  # type: ignore[name-defined]
        def checkMotion(self, s1, s2):  # OMPL's name
            counts["motions"] += 1
            p = np.array([s1[0], s1[1], s1[2]])
            q = np.array([s2[0], s2[1], s2[2]])
            if np.array_equal(p, q):
                return valid(s1)
            return bool(Segment.of(line_points(p, q)).bound(core) >= need)

    ss.setStateValidityChecker(valid)
    motion = ExactMotion(si)
    si.setMotionValidator(motion)
    s, g = space.allocState(), space.allocState()
    for i in range(3):
        s[i], g[i] = float(a[i]), float(b[i])
    ss.setStartAndGoalStates(s, g)
    ss.setPlanner(og.RRTConnect(si) if planner == "rrtconnect" else og.BITstar(si))
    t0 = time.perf_counter()
    ss.solve(float(time_budget))
    elapsed = time.perf_counter() - t0
    if not ss.haveExactSolutionPath():
        raise RouteNotFound(
            f"route: OMPL ({planner}) found no path keeping {need:.6g} from the obstacles "
            f"within {time_budget:g} s; give it more time (--time-budget) or check the scene"
        )
    path = ss.getSolutionPath()
    if simplify:
        og.PathSimplifier(si).simplifyMax(path)
    pts = np.array(
        [[path.getState(i)[j] for j in range(3)] for i in range(path.getStateCount())],
        dtype=np.float64,
    )
    pts[0], pts[-1] = a, b  # OMPL copies them; keep the scenario's exact bits
    log.info(
        "route: OMPL %s, %d vertices after simplification, %d state and %d motion checks, %.3f s",
        planner,
        len(pts),
        counts["states"],
        counts["motions"],
        elapsed,
    )
    return pts


_SEEDED: list[int] = []


def _seed(ou, seed: int) -> None:
    # OMPL accepts one seed per process (a second call only warns); remember the first.
    if not _SEEDED:
        ou.RNG.setSeed(int(seed) + 1)  # OMPL reserves seed 0
        _SEEDED.append(int(seed))
