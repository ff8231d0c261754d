"""The route stage of :func:`opah.plan`: multi-segment paths through via points or around
obstacles, each segment a shape-parameter cubic with a certified clearance.

It runs instead of the paper's polygon sweep when the scenario gives ``via`` points, or when
it has no point obstacles to build the paper's candidate polygons from:

* with ``via = [[x, y, z], ...]``: one segment per leg start → via[0] → … → goal
  (:func:`opah.planning.fit.fit_vias`);
* otherwise the straight segment start → goal when it clears; else a route found by OMPL
  (:func:`opah.planning.ompl_route.find_route`, ``pip install 'opah[route]'``) keeping the
  margin + tool radius + a slack from every obstacle, simplified, and the blends fitted along
  it (:func:`opah.planning.fit.fit_route`).

The result's :attr:`~opah.planning.result.PlanResult.path` is the :class:`opah.Path`;
``settings["family"]`` says which construction won ("via", "straight" or "route") and
``settings["route"]`` what OMPL returned.

The stage works on the scenario's validated values (its scene's core, its float64 start,
goal and via points) and calls the core directly: :class:`~opah.planning.fit.Segment` s are
built, certified and compared there, and only the segments kept become the
:class:`opah.Path`.
"""

from __future__ import annotations

import logging
import math
import time

import numpy as np

from ..curve.path import Path
from ..errors import OpahError
from ..scenario import Scenario
from .fit import FitError, Segment, line_points, route_segments, single_segment, via_segments
from .ompl_route import RouteNotFound, route_vertices
from .result import PlanResult

log = logging.getLogger(__name__)

__all__ = ["DEFAULT_ROUTE_BUDGET", "check_budget", "needs_route", "route_plan"]

#: Seconds OMPL may search for a route when plan() is given no time budget.
DEFAULT_ROUTE_BUDGET = 1.0
#: With a time budget, the share of it BIT* searches; the fit has the rest.
_SEARCH_SHARE = 0.3
# ... but at least this long (s), or 80 % of a budget shorter than that.
_SEARCH_FLOOR = 0.04
#: Routes searched (RRT-Connect, each simplified); the shortest is fitted.
DEFAULT_RESTARTS = 8


def check_budget(budget) -> float | None:
    """A time budget as seconds (a finite number > 0), or None; OpahError naming
    ``time_budget`` otherwise."""
    if budget is None:
        return None
    if (
        isinstance(budget, bool)
        or not isinstance(budget, (int, float, np.integer, np.floating))
        or not math.isfinite(budget)
        or budget <= 0
    ):
        raise OpahError(f"time_budget: expected a finite number of seconds > 0, got {budget!r}")
    return float(budget)


def needs_route(sc: Scenario) -> bool:
    """True when :func:`opah.plan` runs the route stage for ``sc`` (via points, or no polygon)."""
    return sc.needs_route


def _slack(sc: Scenario, need: float) -> float:
    # How much further than the margin the route keeps: the room the blends may use.
    return max(0.25 * need, 1e-3 * sc.chord)


def _energy(segments: list[Segment]) -> float:
    return sum(s.energy() for s in segments)


def _length(pts: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())


def _shortest_route(sc, keep: float, budget: float, seed: int, planner: str, restarts: int):
    """The shortest of ``restarts`` simplified OMPL routes, all searched within ``budget``.

    RRT-Connect stops at its first solution, so each restart is a fresh, differently drawn
    route; simplifyMax shortens each; the shortest one is kept. The first search gets the
    whole budget; later ones what remains (at least a tenth of it each), and none runs once
    the budget is spent.
    """
    t0 = time.perf_counter()
    best = None
    for i in range(restarts):
        left = budget - (time.perf_counter() - t0)
        if i and left <= 0.0:
            break
        try:
            pts = route_vertices(
                sc.obstacles,
                sc.start,
                sc.goal,
                keep,
                time_budget=max(left, 0.1 * budget),
                seed=seed,
                planner=planner,
            )
        except RouteNotFound:
            continue
        if best is None or _length(pts) < _length(best):
            best = pts
    if best is None:
        raise RouteNotFound(
            f"route: OMPL ({planner}) found no path keeping {keep:.6g} from the obstacles "
            f"within {budget:g} s; give it more time (--time-budget) or check the scene"
        )
    return best


def route_plan(
    sc: Scenario,
    *,
    seed: int,
    time_budget: float | None = None,
    planner: str | None = None,
    restarts: int = DEFAULT_RESTARTS,
) -> PlanResult:
    """Plans ``sc`` with the route stage; see the module docstring.

    Args:
        sc: the scenario.
        seed: OMPL's seed (see :func:`~opah.planning.ompl_route.find_route` for what it
            fixes).
        time_budget: seconds for OMPL's search. None (default): up to ``restarts``
            RRT-Connect routes, each simplified, the shortest fitted (within
            :data:`DEFAULT_ROUTE_BUDGET` in all); a number: BIT* for 30 % of it (at least 40 ms, or 80 % of a shorter budget; anytime:
            the best route found when its time is up), simplified, and the fit within the
            rest (the optimised single cubic is abandoned at 95 % of the budget).
        planner: OMPL's planner, "rrtconnect" or "bitstar", instead of the default above.
        restarts: how many RRT-Connect routes are searched without a budget.

    Returns:
        A :class:`PlanResult`: status "ok" with ``path`` set, or "infeasible" with the reason
        when no certified segment fits a leg.

    Raises:
        OpahError naming ``opah[route]`` when a route is needed and OMPL is not installed;
        :class:`~opah.planning.ompl_route.RouteNotFound` when OMPL finds none in the budget.
    """
    t0 = time.perf_counter()
    check_budget(time_budget)
    need = sc.margin + sc.tool_radius
    scene = sc.obstacles.core
    settings: dict = {"seed": int(seed), "segments": 0}
    timings: dict = {}
    try:
        if sc.via is not None:
            settings["family"] = "via"
            pts = np.vstack([sc.start, sc.via, sc.goal])
            segments = via_segments(pts, scene, need)
        elif (straight := Segment.of(line_points(sc.start, sc.goal))).bound(scene) >= need:
            settings["family"] = "straight"
            segments = [straight]
        else:
            settings["family"] = "route"
            slack = _slack(sc, need)
            t1 = time.perf_counter()
            if time_budget is None:
                budget, planner = DEFAULT_ROUTE_BUDGET, planner or "rrtconnect"
                pts = _shortest_route(sc, need + slack, budget, seed, planner, restarts)
            else:
                # Anytime: BIT* improves its route for most of the budget; the fit gets the
                # rest (the blends take milliseconds, the optimised cubic stops at the end).
                budget, planner = float(time_budget), planner or "bitstar"
                search = max(_SEARCH_SHARE * budget, min(0.8 * budget, _SEARCH_FLOOR))
                try:
                    pts = route_vertices(
                        sc.obstacles,
                        sc.start,
                        sc.goal,
                        need + slack,
                        time_budget=search,
                        seed=seed,
                        planner=planner,
                    )
                except RouteNotFound:
                    raise RouteNotFound(
                        f"route: OMPL ({planner}) found no path keeping {need + slack:.6g} from "
                        f"the obstacles within the time budget of {budget:g} s; give it more "
                        "time (--time-budget) or check the scene"
                    ) from None
            timings["ompl"] = time.perf_counter() - t1
            settings["route"] = {
                "planner": planner,
                "time_budget": budget,
                "slack": slack,
                "vertices": pts.tolist(),
            }
            t2 = time.perf_counter()
            segments = route_segments(pts, scene, need, slack)
            # A single cubic can follow a route of a few corners at most.
            deadline = None if time_budget is None else t0 + 0.95 * float(time_budget)
            single = (
                single_segment(pts, scene, need, deadline=deadline) if 2 < len(pts) <= 12 else None
            )
            # One optimised cubic replaces the blends when it is smoother (then there is no
            # join at all); the blends are kept otherwise.
            if single is not None and single.energy() < _energy(segments):
                segments = [single]
            timings["fit"] = time.perf_counter() - t2
    except FitError as exc:
        timings["total"] = time.perf_counter() - t0
        return PlanResult("infeasible", sc, str(exc), timings=timings, settings=settings)
    # The path's certificate: every segment's, less the tool (as opah.clearance(path) gives).
    bounds = [s.bound(scene) - sc.tool_radius for s in segments]
    lower = min(bounds)
    path = Path([s.curve() for s in segments])
    settings["segments"] = len(path)
    settings["continuity"] = list(path.continuity)
    settings["clearance"] = lower
    if not lower >= sc.margin:  # pragma: no cover - every segment was certified
        reason = f"segment {int(np.argmin(bounds))} of the fitted path is closer than the margin"
        return PlanResult("infeasible", sc, reason, timings=timings, settings=settings)
    timings["total"] = time.perf_counter() - t0
    log.info(
        "route: %s, %d segment(s), certified clearance %.6g, in %.3f s",
        settings["family"],
        len(path),
        lower,
        timings["total"],
    )
    return PlanResult("ok", sc, timings=timings, settings=settings, route_path=path)
