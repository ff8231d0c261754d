"""A collision-free polyline from start to goal in R³, found by OMPL (``pip install 'opah[route]'``).

OMPL (the Open Motion Planning Library, PyPI ``ompl`` ≥ 2, nanobind bindings) plans in a
:class:`ompl.base.RealVectorStateSpace` of dimension 3 bounded by the scene's bounding box
(grown by a fifth of its diagonal on every side). Its checks are opah's exact distances:

* a state is valid when :func:`opah.scene.clearance.point_clearance` ≥ the vertex clearance
  (the start and the goal: ≥ the edge clearance);
* a motion (a straight edge) is valid when both its ends are valid states and the certified
  clearance of the whole segment (:func:`opah.scene.clearance.segment_clearance`) is ≥ the
  edge clearance — not a check at sampled points.

The vertex clearance may exceed the edge clearance: the fit rounds every corner within a
ball about its vertex, so only the vertices need room beyond the margin, while an edge may
thread a corridor as narrow as the margin allows (a slot).

The first solution is shortened with ``PathSimplifier.simplifyMax``, which uses the same
checks (every vertex it adds is a motion's end), so every edge of the returned polyline is
certified clear and every inner vertex keeps the vertex clearance.
"""

from __future__ import annotations

import logging
import math
import threading
import time

import numpy as np

from .. import _core
from .._validate import as_array
from ..errors import OpahError
from ..scene.kinds import Box, Capsule, ConvexHull, Mesh, Point, PointCloud, Sphere
from ..scene.scene import Scene, as_scene

log = logging.getLogger(__name__)

__all__ = [
    "PLANNERS",
    "RouteNotFound",
    "check_ends",
    "find_route",
    "ompl_seed",
    "route_available",
    "route_vertices",
    "scene_bounds",
    "timed_route",
]

#: Passes of vertex shortcuts after a simplification cut short by its deadline.
_MERGE_PASSES = 8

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
    vertex_clearance: float | None = None,
    time_budget: float = 1.0,
    seed: int = 0,
    stream: int = 0,
    planner: str = "rrtconnect",
    simplify: bool = True,
    bounds=None,
    work: int | None = None,
) -> np.ndarray:
    """A polyline from ``start`` to ``goal`` whose every edge keeps ``clearance`` from ``scene``
    and every inner vertex ``vertex_clearance``.

    Args:
        scene: the obstacles.
        start, goal: (3,) each, scene units.
        clearance: the distance every edge keeps (margin + tool radius).
        vertex_clearance: the distance every inner vertex keeps, ≥ ``clearance`` (default:
            ``clearance``); the start and the goal need only ``clearance``.
        time_budget: seconds OMPL may plan (> 0); simplification comes on top.
        seed: the route's seed (an int ≥ 0) and ``stream`` the search's index under it: the
            pair fixes every random draw of the search and of the simplification (see
            :func:`ompl_seed`), so the route is the same whatever was planned before it in
            the process, in any order (with RRT-Connect, which stops at its first solution;
            BIT* is anytime, so its route also depends on how far it got in the budget).
        stream: which of several searches under one seed this is (0, 1, …).
        planner: "rrtconnect" (default; stops at its first solution) or "bitstar" (BIT*,
            improves its solution until the budget is spent).
        simplify: shorten with ``PathSimplifier.simplifyMax`` (same exact checks).
        bounds: (2, 3) sampling box; default :func:`scene_bounds`.
        work: stop the search after this many validity checks (states and motions), or at
            ``time_budget``, whichever comes first. A search stopped by ``work`` (BIT* then
            improves its route for a fixed amount of work) is a pure function of the
            arguments, as RRT-Connect's is.

    Returns:
        (n, 3) float64 vertices, n ≥ 2, first = start, last = goal.

    Raises:
        OpahError naming ``opah[route]`` when OMPL is not installed, or ``start``/``goal``
        when it is closer than ``clearance`` to the obstacles; :class:`RouteNotFound` when
        OMPL finds no exact solution within the budget.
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
        vertex_clearance=None if vertex_clearance is None else float(vertex_clearance),
        time_budget=float(time_budget),
        seed=int(seed),
        stream=int(stream),
        planner=planner,
        simplify=simplify,
        bounds=box,
        work=None if work is None else int(work),
    )


def route_vertices(
    scene: Scene,
    a: np.ndarray,
    b: np.ndarray,
    need: float,
    *,
    vertex_clearance: float | None = None,
    time_budget: float,
    seed: int,
    stream: int = 0,
    planner: str,
    simplify: bool = True,
    bounds: np.ndarray | None = None,
    work: int | None = None,
    deadline: float | None = None,
) -> np.ndarray:
    """:func:`find_route` for values already checked (a validated scene, start ``a`` and
    goal ``b`` (3,) float64, ``need`` the clearance, a known planner and a budget > 0).

    ``deadline`` (a ``time.perf_counter()`` value): the simplification stops there (OMPL's
    ``PathSimplifier.simplify`` under a termination condition; every step it completed is
    kept, each certified as every motion is); None: ``simplifyMax``, to the end."""
    return timed_route(
        scene,
        a,
        b,
        need,
        vertex_clearance=vertex_clearance,
        limits=(time_budget, work, deadline),
        seed=seed,
        stream=stream,
        planner=planner,
        simplify=simplify,
        bounds=bounds,
    )[0]


def timed_route(
    scene, a, b, need, *, vertex_clearance, limits, seed, stream, planner, simplify, bounds
):
    """(vertices, seconds the simplification took) of :func:`route_vertices`; ``limits`` is
    (time_budget, work, deadline)."""
    ob, og, ou = _ompl()
    box = scene_bounds(scene, a, b) if bounds is None else bounds
    corner = need if vertex_clearance is None else max(vertex_clearance, need)
    check_ends(scene, a, b, need)
    ou.setLogLevel(ou.LOG_NONE)
    with _OMPL_SEEDING:
        # Every OMPL object of this search is made after the reseed, so each of their
        # generators draws its seed from the reseeded sequence, in the same order each time.
        ou.RNG.setSeed(ompl_seed(seed, stream))
        pts, counts, elapsed = _search(
            ob, og, scene.core, a, b, (need, corner), box, limits, planner, simplify
        )
    log.info(
        "route: OMPL %s, %d vertices after simplification, %d state and %d motion checks, "
        "%.3f s and %.3f s simplifying",
        planner,
        len(pts),
        counts["states"],
        counts["motions"],
        elapsed,
        counts["simplify"],
    )
    return pts, counts["simplify"]


def _search(ob, og, core, a, b, needs, box, limits, planner, simplify, then=None):
    need, corner = needs
    time_budget, work, deadline = limits
    ends = (tuple(a.tolist()), tuple(b.tolist()))
    space = ob.RealVectorStateSpace(3)
    rb = ob.RealVectorBounds(3)
    for i in range(3):
        rb.setLow(i, float(box[0, i]))
        rb.setHigh(i, float(box[1, i]))
    space.setBounds(rb)
    ss = og.SimpleSetup(space)
    si = ss.getSpaceInformation()
    counts = {"states": 0, "motions": 0, "simplify": 0.0}
    # A state's validity, by its coordinates: the motions of a search share their end states
    # (BIT* tries many edges at each vertex). Every call still counts as a check, so a
    # search stopped by ``work`` goes exactly as far as without the memo.
    known = {}

    def valid(state) -> bool:
        counts["states"] += 1
        p = (state[0], state[1], state[2])
        ok = known.get(p)
        if ok is None:
            ok = known[p] = _core.point_bound(np.array(p), core) >= (need if p in ends else corner)
        return ok

    class ExactMotion(ob.MotionValidator):
        def checkMotion(self, s1, s2):  # OMPL's name
            counts["motions"] += 1
            p = (s1[0], s1[1], s1[2])
            q = (s2[0], s2[1], s2[2])
            if not (valid(s1) and (p == q or valid(s2))):
                return False
            return p == q or _segment_bound(p, q, core) >= need

    ss.setStateValidityChecker(valid)
    motion = ExactMotion(si)
    si.setMotionValidator(motion)
    s, g = space.allocState(), space.allocState()
    for i in range(3):
        s[i], g[i] = float(a[i]), float(b[i])
    ss.setStartAndGoalStates(s, g)
    ss.setPlanner(og.RRTConnect(si) if planner == "rrtconnect" else og.BITstar(si))
    if then is not None:  # the search run another way (opah.planning.ompl_checkpoints)
        return then(og, ss, si, (a, b), counts)
    stop = ob.timedPlannerTerminationCondition(float(time_budget))
    if work is not None:
        spent = ob.PlannerTerminationCondition(lambda: counts["states"] + counts["motions"] >= work)
        stop = ob.plannerOrTerminationCondition(stop, spent)
    t0 = time.perf_counter()
    ss.solve(stop)
    elapsed = time.perf_counter() - t0
    if not ss.haveExactSolutionPath():
        raise RouteNotFound(
            f"route: OMPL ({planner}) found no path keeping {need:.6g} from the obstacles "
            f"within {time_budget:g} s; give it more time (--time-budget) or check the scene"
        )
    path = ss.getSolutionPath()
    t1 = time.perf_counter()
    if simplify and deadline is None:
        og.PathSimplifier(si).simplifyMax(path)
    elif simplify:
        # One pass of vertex shortcuts at least (at most one motion check per vertex): a
        # route left raw has every corner of the search, each of which the fit must blend.
        ps = og.PathSimplifier(si)
        ps.reduceVertices(path)
        if deadline > time.perf_counter():
            ps.simplify(
                path, ob.timedPlannerTerminationCondition(deadline - time.perf_counter()), False
            )
            # Cut short, OMPL's simplification can end on its B-spline subdivision (it smooths
            # before it shortcuts again): a hundred close vertices. Passes of vertex
            # shortcuts merge them back (each at most one motion check per vertex).
            for _ in range(_MERGE_PASSES):
                if path.getStateCount() <= 3 or not ps.reduceVertices(path):
                    break
    counts["simplify"] = time.perf_counter() - t1
    return _vertices(path, a, b), counts, elapsed


def _vertices(path, a, b) -> np.ndarray:
    pts = np.array(
        [[path.getState(i)[j] for j in range(3)] for i in range(path.getStateCount())],
        dtype=np.float64,
    )
    pts[0], pts[-1] = a, b  # OMPL copies them; keep the scenario's exact bits
    return pts


# The motion check runs thousands of times per search: it computes in Python floats what
# Segment.of(line_points(p, q)).bound computes in numpy (the same operations in the same
# order, so the same bits), without numpy's per-call cost on (3,) arrays.
_ZERO3 = np.zeros(3)


def _segment_bound(p: tuple[float, float, float], q: tuple[float, float, float], core) -> float:
    """The certified clearance of the straight segment p–q (control points at the thirds,
    λ = 0): ``Segment.of(line_points(p, q)).bound(core)``."""
    (ax, ay, az), (bx, by, bz) = p, q
    dx, dy, dz = bx - ax, by - ay, bz - az
    cp = np.array(
        [
            p,
            (ax + dx / 3.0, ay + dy / 3.0, az + dz / 3.0),
            (ax + 2.0 * dx / 3.0, ay + 2.0 * dy / 3.0, az + 2.0 * dz / 3.0),
            q,
        ]
    )
    return _core.clearance(cp, _ZERO3, core, "nonnegative", None)[1]


def check_ends(scene: Scene, start: np.ndarray, goal: np.ndarray, clearance: float) -> None:
    """Raises an OpahError naming ``start`` or ``goal`` when it is closer than ``clearance``
    to the obstacles (inside one, or within the margin + tool radius): no path from it can
    keep the margin, and no search should be spent finding that out. ``start``, ``goal``:
    (3,) float64, checked."""
    for name, p in (("start", start), ("goal", goal)):
        d = _core.point_bound(p, scene.core)
        if d < clearance:
            where = "inside an obstacle" if d <= 0.0 else f"{d:.6g} from the obstacles"
            raise OpahError(
                f"{name}: ({p[0]:.6g}, {p[1]:.6g}, {p[2]:.6g}) is {where}, closer than the "
                f"margin + tool radius {clearance:.6g}; no path from it keeps the margin"
            )


# OMPL's seed sequence is one per process: a search reseeds it and makes its objects under
# this lock, so searches in two threads cannot interleave their draws.
_OMPL_SEEDING = threading.Lock()


def ompl_seed(seed: int, stream: int = 0) -> int:
    """The seed OMPL's generator sequence is reset to before the search (``seed``, ``stream``).

    OMPL gives every random generator it makes (the state sampler's, the nearest-neighbour
    structure's, the simplifier's, …) the next number of one process-wide sequence, which
    ``ompl.util.RNG.setSeed`` resets (OMPL logs that generators made before the reset keep
    their draws; a search makes its own afresh after it). The value is drawn from
    ``numpy.random.SeedSequence(seed, spawn_key=(stream,))``, in [1, 2³¹ − 1] (OMPL
    reserves 0).

    >>> ompl_seed(0) == ompl_seed(0) != ompl_seed(0, 1)
    True
    """
    word = int(np.random.SeedSequence(int(seed), spawn_key=(int(stream),)).generate_state(1)[0])
    return word % (2**31 - 1) + 1
