"""How the route stage spends OMPL searches (:mod:`opah.planning.ompl_route`): the shortest of
several seeded searches (:func:`shortest_route`, a pure function of its arguments) and, under
a time budget, RRT-Connect then BIT* within it, simplification included
(:func:`anytime_route`).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from ..scene.scene import Scene
from .ompl_checkpoints import checkpoint_routes
from .ompl_route import RouteNotFound, route_vertices, timed_route

__all__ = ["CHECKPOINTS", "SOLVE_SHARE", "anytime_route", "anytime_routes", "shortest_route"]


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
    """The shortest of :func:`anytime_routes`."""
    found = anytime_routes(
        scene,
        start,
        goal,
        clearance,
        vertex_clearance=vertex_clearance,
        time_budget=time_budget,
        seed=seed,
    )
    return min(found, key=_length)


#: BIT*'s checkpoints in a budget of 0.25 s or more, in validity checks: the default's
#: search (:data:`opah.planning.route.DEFAULT_ROUTE_WORK`, the same seed and stream), then
#: twice as many each time.
CHECKPOINTS = tuple(6000 * 2**k for k in range(12))


def anytime_routes(
    scene: Scene,
    start: np.ndarray,
    goal: np.ndarray,
    clearance: float,
    *,
    vertex_clearance: float | None = None,
    time_budget: float,
    seed: int = 0,
) -> list[np.ndarray]:
    """Routes found **and simplified** within ``time_budget`` seconds in all (values already
    checked), for the fit to choose from: BIT*'s first (the default's route, when its
    checkpoint is reached), then RRT-Connect's, then BIT*'s later ones.

    In a budget of 0.25 s or more BIT* (stream 0, as the default's search) reports its route
    at each of :data:`CHECKPOINTS` it reaches and at the end of its time
    (:func:`~opah.planning.ompl_checkpoints.checkpoint_routes`): its first is the route the plan
    without a budget fits, so a budget that reaches it has every candidate of the default
    (and a longer budget every checkpoint of a shorter one). In a shorter budget BIT* (its
    own stream) reports its route at the end.

    RRT-Connect stops at its first solution, which it usually finds quickest; in a budget of
    0.25 s or more each attempt has at most a quarter of it, and one that finds nothing is
    restarted with the next stream (0, 1, …) while half of the budget is left; in a shorter
    budget an attempt has :data:`SOLVE_SHARE` of what is left (the rest is the
    simplification's) and is restarted while 5 % is left. BIT* (its own stream) then
    improves a route of its own in the time that is left less twice what RRT-Connect's
    simplification took, or a tenth of the budget if less (its own simplification's share),
    when that is at least a tenth of the budget. Every simplification stops at the end of the budget with the steps it
    completed. The result depends on the clock, unlike :func:`shortest_route`.

    Raises:
        :class:`RouteNotFound` when neither finds a route in the budget.
    """
    t0 = time.perf_counter()
    end = t0 + time_budget
    kw: dict[str, Any] = {"vertex_clearance": vertex_clearance, "seed": seed}
    kw.update(simplify=True, bounds=None)
    found: list[np.ndarray] = []
    simplifying = 0.0
    stream = 0
    # RRT-Connect's time to a first solution has a long tail: restarts (a fresh stream each)
    # of at most a quarter of the budget cut it.
    # BIT* keeps at least half of a budget of 0.25 s or more (some scenes it solves sooner
    # than RRT-Connect); in a shorter one it would hardly find a route, RRT-Connect may.
    long = time_budget >= 0.25
    keep = 0.5 if long else 0.05
    # A budget of 0.25 s or more simplifies to the end (simplifyMax, milliseconds): cut short,
    # OMPL's simplification can leave its B-spline's many vertices, too many for the single
    # cubic, whose smoothness is what a longer budget is for. A shorter budget cuts it.
    cut = None if long else end
    while not found:
        left = end - time.perf_counter()
        if left < keep * time_budget:
            break
        solve = min(left, 0.25 * time_budget) if long else SOLVE_SHARE * left
        try:
            pts, simplifying = timed_route(
                scene,
                start,
                goal,
                clearance,
                limits=(solve, None, cut),
                stream=stream,
                planner="rrtconnect",
                **kw,
            )
            found.append(pts)
        except RouteNotFound:
            stream += 1
    # BIT*'s own route is near its shortest already: simplifying it takes a fraction of what
    # RRT-Connect's took, so it keeps twice that at most, and at most a tenth of the budget.
    solve = end - time.perf_counter() - min(2.0 * simplifying, 0.1 * time_budget)
    if long and solve >= 0.1 * time_budget:
        try:
            routes = checkpoint_routes(
                scene,
                start,
                goal,
                clearance,
                vertex_clearance=vertex_clearance,
                time_budget=solve,
                seed=seed,
                checkpoints=CHECKPOINTS,
            )
        except RouteNotFound:
            routes = []
        # The default's route first (when its checkpoint was reached), then the shortest.
        found = routes[:1] + sorted(found + routes[1:], key=_length)
    elif solve >= 0.1 * time_budget:
        try:
            found.append(
                timed_route(
                    scene,
                    start,
                    goal,
                    clearance,
                    limits=(solve, None, cut),
                    stream=_BITSTAR_STREAM,
                    planner="bitstar",
                    **kw,
                )[0]
            )
        except RouteNotFound:
            pass
    if not found:
        raise RouteNotFound(
            f"route: OMPL found no path keeping {clearance:.6g} from the obstacles within the "
            f"time budget of {time_budget:g} s; give it more time (--time-budget) or check "
            "the scene"
        )
    if long:
        return found
    return sorted(found, key=_length)  # the fit takes them in order while time is left


#: In a time budget under 0.25 s, the share of what is left an RRT-Connect attempt may
#: search (the rest is for simplifying the route it finds).
SOLVE_SHARE = 0.6

#: BIT*'s stream in :func:`anytime_route` (apart from RRT-Connect's restarts 0, 1, …).
_BITSTAR_STREAM = 1000


def _length(pts: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())
