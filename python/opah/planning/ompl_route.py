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
from typing import Any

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
    "anytime_route",
    "check_ends",
    "find_route",
    "ompl_seed",
    "route_available",
    "route_vertices",
    "scene_bounds",
    "shortest_route",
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
) -> np.ndarray:
    """:func:`find_route` for values already checked (a validated scene, start ``a`` and
    goal ``b`` (3,) float64, ``need`` the clearance, a known planner and a budget > 0)."""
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
            ob, og, scene.core, a, b, (need, corner), box, (time_budget, work), planner, simplify
        )
    log.info(
        "route: OMPL %s, %d vertices after simplification, %d state and %d motion checks, %.3f s",
        planner,
        len(pts),
        counts["states"],
        counts["motions"],
        elapsed,
    )
    return pts


def _search(ob, og, core, a, b, needs, box, limits, planner, simplify):
    need, corner = needs
    time_budget, work = limits
    ends = (tuple(a.tolist()), tuple(b.tolist()))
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
        p = (state[0], state[1], state[2])
        return point_bound(np.array(p), core) >= (need if p in ends else corner)

    class ExactMotion(ob.MotionValidator):
        def checkMotion(self, s1, s2):  # OMPL's name
            counts["motions"] += 1
            p = np.array([s1[0], s1[1], s1[2]])
            q = np.array([s2[0], s2[1], s2[2]])
            if not (valid(s1) and (np.array_equal(p, q) or valid(s2))):
                return False
            return bool(np.array_equal(p, q) or Segment.of(line_points(p, q)).bound(core) >= need)

    ss.setStateValidityChecker(valid)
    motion = ExactMotion(si)
    si.setMotionValidator(motion)
    s, g = space.allocState(), space.allocState()
    for i in range(3):
        s[i], g[i] = float(a[i]), float(b[i])
    ss.setStartAndGoalStates(s, g)
    ss.setPlanner(og.RRTConnect(si) if planner == "rrtconnect" else og.BITstar(si))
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
    if simplify:
        og.PathSimplifier(si).simplifyMax(path)
    pts = np.array(
        [[path.getState(i)[j] for j in range(3)] for i in range(path.getStateCount())],
        dtype=np.float64,
    )
    pts[0], pts[-1] = a, b  # OMPL copies them; keep the scenario's exact bits
    return pts, counts, elapsed


def check_ends(scene: Scene, start: np.ndarray, goal: np.ndarray, clearance: float) -> None:
    """Raises an OpahError naming ``start`` or ``goal`` when it is closer than ``clearance``
    to the obstacles (inside one, or within the margin + tool radius): no path from it can
    keep the margin, and no search should be spent finding that out. ``start``, ``goal``:
    (3,) float64, checked."""
    for name, p in (("start", start), ("goal", goal)):
        d = point_bound(p, scene.core)
        if d < clearance:
            where = "inside an obstacle" if d <= 0.0 else f"{d:.6g} from the obstacles"
            raise OpahError(
                f"{name}: ({p[0]:.6g}, {p[1]:.6g}, {p[2]:.6g}) is {where}, closer than the "
                f"margin + tool radius {clearance:.6g}; no path from it keeps the margin"
            )


def shortest_route(
    scene: Scene,
    start: np.ndarray,
    goal: np.ndarray,
    clearance: float,
    *,
    vertex_clearance: float | None = None,
    restarts: int = 8,
    seed: int = 0,
    time_limit: float = 1.0,
    planner: str = "rrtconnect",
    work: int | None = None,
) -> np.ndarray:
    """The shortest of ``restarts`` simplified routes (:func:`route_vertices`, values already
    checked), search i seeded with (``seed``, i).

    Every search runs, each within ``work`` validity checks and ``time_limit`` seconds of
    its own, so with RRT-Connect (which stops at its first solution) the result is a pure
    function of the arguments: it depends on the clock only when a search runs out of its
    time before its work (then it is skipped).

    Raises:
        :class:`RouteNotFound` when no search finds a route.
    """
    best = None
    for i in range(int(restarts)):
        try:
            pts = route_vertices(
                scene,
                start,
                goal,
                clearance,
                vertex_clearance=vertex_clearance,
                time_budget=time_limit,
                seed=seed,
                stream=i,
                planner=planner,
                work=work,
            )
        except RouteNotFound:
            continue
        if best is None or _length(pts) < _length(best):
            best = pts
    if best is None:
        raise RouteNotFound(
            f"route: OMPL ({planner}) found no path keeping {clearance:.6g} from the obstacles "
            f"in {restarts} searches of {time_limit:g} s; give it more time (--time-budget) "
            "or check the scene"
        )
    return best


def anytime_route(
    scene: Scene,
    start: np.ndarray,
    goal: np.ndarray,
    clearance: float,
    *,
    vertex_clearance: float | None = None,
    time_budget: float,
    seed: int = 0,
) -> np.ndarray:
    """The shorter of an RRT-Connect route and a BIT* route (:func:`route_vertices`, values
    already checked), both found within ``time_budget`` seconds in all.

    RRT-Connect stops at its first solution, which it usually finds quickest; in a budget of
    0.25 s or more each attempt has at most a quarter of it, and one that finds nothing is
    restarted with the next stream (0, 1, …) while half of the budget is left; in a shorter
    budget one attempt has it all. BIT* (its own stream) then
    improves a route of its own in the time that is left (when at least a tenth of the
    budget is). Both are
    simplified. The result depends on how far BIT* got:
    on the clock, unlike :func:`shortest_route`.

    Raises:
        :class:`RouteNotFound` when neither finds a route in the budget.
    """
    t0 = time.perf_counter()
    kw: dict[str, Any] = {"vertex_clearance": vertex_clearance, "seed": seed}
    found: list[np.ndarray] = []
    stream = 0
    # RRT-Connect's time to a first solution has a long tail: restarts (a fresh stream each)
    # of at most a quarter of the budget cut it.
    # BIT* keeps at least half of a budget of 0.25 s or more (some scenes it solves sooner
    # than RRT-Connect); in a shorter one it would hardly find a route, RRT-Connect may.
    keep, attempt = (0.5, 0.25) if time_budget >= 0.25 else (0.05, 1.0)
    while not found:
        left = time_budget - (time.perf_counter() - t0)
        if left < keep * time_budget:
            break
        try:
            found.append(
                route_vertices(
                    scene,
                    start,
                    goal,
                    clearance,
                    time_budget=min(left, attempt * time_budget),
                    stream=stream,
                    planner="rrtconnect",
                    **kw,
                )
            )
        except RouteNotFound:
            stream += 1
    left = time_budget - (time.perf_counter() - t0)
    if left >= 0.1 * time_budget:
        try:
            found.append(
                route_vertices(
                    scene,
                    start,
                    goal,
                    clearance,
                    time_budget=left,
                    stream=_BITSTAR_STREAM,
                    planner="bitstar",
                    **kw,
                )
            )
        except RouteNotFound:
            pass
    if not found:
        raise RouteNotFound(
            f"route: OMPL found no path keeping {clearance:.6g} from the obstacles within the "
            f"time budget of {time_budget:g} s; give it more time (--time-budget) or check "
            "the scene"
        )
    return min(found, key=_length)


#: BIT*'s stream in :func:`anytime_route` (apart from RRT-Connect's restarts 0, 1, …).
_BITSTAR_STREAM = 1000


def _length(pts: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())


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
