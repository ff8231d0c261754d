"""The route stage of :func:`opah.plan`: multi-segment paths through via points or around
obstacles, each segment a shape-parameter cubic with a certified clearance.

It runs instead of the paper's polygon sweep when the scenario gives ``via`` points, or when
it has no point obstacles to build the paper's candidate polygons from:

* with ``via = [[x, y, z], ...]``: one segment per leg start → via[0] → … → goal
  (:func:`opah.planning.fit.fit_vias`);
* otherwise the straight segment start → goal when it clears; else a route found by OMPL
  (:mod:`opah.planning.ompl_route`, ``pip install 'opah[route]'``) whose edges keep the
  margin + tool radius from every obstacle and whose inner vertices keep a slack more (the
  room the blends round the corners in), simplified, and the segments fitted along it
  (:func:`opah.planning.fit.fit_route`, and one cubic, the shortest then the smoothest near
  it, :func:`opah.planning.single_cubic.single_segment`); of every route's candidates the
  smoothest of the nearly shortest wins (:mod:`opah.planning.route_rank`).

Without a time budget the route is BIT* stopped after :data:`DEFAULT_ROUTE_WORK` validity
checks (RRT-Connect restarts when BIT* found none), so the result is a pure function of
(scenario, seed) in any process and order (OMPL is reseeded for every search,
:func:`opah.planning.ompl_route.ompl_seed`). With a budget it is anytime
(:func:`opah.planning.route_search.anytime_routes`: every route found is fitted while time
is left, the default's first when the budget reaches it), and depends on the clock.

The result's :attr:`~opah.planning.result.PlanResult.path` is the :class:`opah.Path`;
``settings["family"]`` says which construction won ("via", "straight" or "route") and
``settings["route"]`` what OMPL returned (the vertices of the route whose fit won, how many
routes were found and how many candidates fitted).

The stage works on the scenario's validated values (its scene's core, its float64 start,
goal and via points) and calls the core directly: :class:`~opah.planning.fit.Segment` s are
built, certified and compared there, and only the segments kept become the
:class:`opah.Path`.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..curve.path import Path
from ..errors import OpahError
from ..scenario import Scenario
from .fit import FitError, Segment, line_points, route_segments, via_segments
from .ompl_route import RouteNotFound, check_ends, route_vertices
from .result import PlanResult
from .route_rank import best_candidate
from .route_search import anytime_routes, shortest_route
from .single_cubic import single_segment

log = logging.getLogger(__name__)

__all__ = [
    "DEFAULT_ROUTE_BUDGET",
    "SHORT_BUDGET",
    "SHORT_FIT_SHARE",
    "RouteStage",
    "check_budget",
    "needs_route",
    "route_plan",
    "route_stage",
]

#: Without a time budget: the validity checks (states and motions) BIT* spends on a route.
DEFAULT_ROUTE_WORK = 6000
#: ... and the seconds it may take at most (a safety net: a search stopped by it depends on
#: the clock).
DEFAULT_ROUTE_BUDGET = 60.0
#: Without a budget, when BIT* found no route: RRT-Connect restarts, each stopped after this
#: many validity checks (or :data:`DEFAULT_ROUTE_BUDGET` seconds) ...
RESTART_WORK = 10_000
#: ... and how many (each simplified; the shortest is fitted).
DEFAULT_RESTARTS = 8


#: A time budget under this many seconds is *short*: the route stage keeps
#: :data:`SHORT_FIT_SHARE` of it for the fit, fits each route's single cubic first, in its
#: quick form (:func:`~opah.planning.single_cubic.single_segment` ``quick=True``), and the
#: blends after it (the search's own split changes at the same point,
#: :func:`~opah.planning.route_search.anytime_routes`).
SHORT_BUDGET = 0.25
#: The share of a short budget kept back for the fit.
SHORT_FIT_SHARE = 0.25


def _fit_reserve(budget: float) -> float:
    """Seconds of a time budget kept back for the fit: :data:`SHORT_FIT_SHARE` of a short
    budget, else a quarter of it up to 1 s. In a short budget the quick single cubic (about
    180 evaluations of the certificate, 4–10 ms on the shipped scenes' routes on a loaded
    2-core machine) and the blends (a few ms) share it; with a tenth (the reserve before
    the quick fit) the single cubic never ran at 0.05 s and the shelf's path followed its
    route (+4–8 % against OMPL BIT*'s simplified path). In a longer budget the full single
    cubic (0.02–0.3 s on a quiet machine, several times that under load) makes the path
    smooth and stops at 0.95 of the budget with the smoothest certified curve so far, else
    the blends stay; a narrow passage needs what the search can have (at the same budget
    OMPL's BIT* alone searches all of it): measured on a loaded 2-core machine, a tenth left
    the single cubic too little at 0.5 s and 5 s (∫κ² ds 2–7× the default's), 40 % left
    `narrow_slot`'s slot unfound at 0.5 s."""
    return SHORT_FIT_SHARE * budget if budget < SHORT_BUDGET else min(0.25 * budget, 1.0)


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
    # How much further than the margin the route's inner vertices keep: the room the blends
    # round the corners in (the edges keep the margin only, so a slot stays as wide as the
    # margin leaves it).
    return max(0.25 * need, 1e-3 * sc.chord)


def _energy(segments: list[Segment]) -> float:
    return sum(s.energy() for s in segments)


def _search(sc, need: float, slack: float, seed: int, time_budget, planner):
    """(routes, (planner used, seconds it had)) for the route stage's search: the routes'
    vertices, in the order the fit takes them."""
    ends = (sc.obstacles, sc.start, sc.goal, need)
    corner = need + slack
    if time_budget is not None:
        budget = float(time_budget)
        search = budget - _fit_reserve(budget)
        kw: dict[str, Any] = {"vertex_clearance": corner, "time_budget": search, "seed": seed}
        try:
            if planner is None:
                return anytime_routes(*ends, **kw), ("rrtconnect+bitstar", search)
            return [route_vertices(*ends, planner=planner, **kw)], (planner, search)
        except RouteNotFound:
            raise RouteNotFound(
                f"route: OMPL found no path keeping {need:.6g} from the obstacles within the "
                f"time budget of {budget:g} s; give it more time (--time-budget) or check "
                "the scene"
            ) from None
    if planner in (None, "bitstar"):
        try:
            pts = route_vertices(
                *ends,
                vertex_clearance=corner,
                time_budget=DEFAULT_ROUTE_BUDGET,
                seed=seed,
                planner="bitstar",
                work=DEFAULT_ROUTE_WORK,
            )
            return [pts], ("bitstar", DEFAULT_ROUTE_BUDGET)
        except RouteNotFound:
            if planner == "bitstar":
                raise
    pts = shortest_route(
        *ends,
        vertex_clearance=corner,
        restarts=DEFAULT_RESTARTS,
        seed=seed,
        time_limit=DEFAULT_ROUTE_BUDGET,
        planner="rrtconnect",
        work=RESTART_WORK,
    )
    return [pts], ("rrtconnect", DEFAULT_ROUTE_BUDGET)


def _fit_routes(sc, routes, need: float, slack: float, t0: float, seconds):
    """(segments, index of their route, candidates fitted): every route in turn fitted with
    the blends and, for a route of a few corners, one cubic (the shortest, then the
    smoothest near it: :func:`~opah.planning.single_cubic.single_segment`), the candidates
    ranked by :func:`~opah.planning.route_rank.best_candidate`. Under a budget a route is
    fitted only while time is left (the first always, with its blends), the blends to its
    end and the single cubic to 95 % of it; in a short budget (:data:`SHORT_BUDGET`) the
    single cubic is the quick one and comes before the blends."""
    scene = sc.obstacles.core
    end = None if seconds is None else t0 + seconds
    deadline = None if seconds is None else t0 + 0.95 * seconds
    quick = seconds is not None and seconds < SHORT_BUDGET
    cands: list[tuple[list[Segment], int]] = []
    failed: FitError | None = None

    def single(pts, i) -> None:
        # A single cubic can follow a route of a few corners at most.
        if 2 < len(pts) <= 12 and (deadline is None or time.perf_counter() < deadline):
            seg = single_segment(pts, scene, need, deadline=deadline, shortest=True, quick=quick)
            if seg is not None:
                cands.append(([seg], i))

    def past_deadline() -> bool:
        return deadline is not None and time.perf_counter() > deadline

    def blends(pts, i) -> bool:
        nonlocal failed
        try:
            cands.append((route_segments(pts, scene, need, slack, deadline=end), i))
        except FitError as exc:
            failed = exc
            return False
        return True

    for i, pts in enumerate(routes):
        if cands and past_deadline():
            break
        if not quick:
            if blends(pts, i):
                single(pts, i)
            continue
        single(pts, i)
        # Past the deadline the blends try one blend per reach pair until one clears
        # (milliseconds over the budget): only when they are the route's only candidate.
        if not (cands and cands[-1][1] == i and past_deadline()):
            blends(pts, i)
    if not cands:
        raise failed or FitError("route: no route to fit")
    k = best_candidate(
        [sum(s.length() for s in c) for c, _ in cands], [_energy(c) for c, _ in cands]
    )
    return cands[k][0], cands[k][1], len(cands)


@dataclass(frozen=True)
class RouteStage:
    """What the route stage found: ``status`` "ok" with the certified segments
    (:attr:`curves`, each an :class:`opah.Curve`, and their common certificate
    :attr:`clearance`), or "infeasible" with the ``reason``; ``settings`` and ``timings`` as
    :attr:`PlanResult.settings`/``timings`` record them (:meth:`settings_for` adds the path's)."""

    status: str
    reason: str | None
    settings: dict
    timings: dict
    curves: tuple = ()
    clearance: float | None = None

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def settings_for(self, path: Path) -> dict:
        """The settings of the result whose path is ``path`` (the :attr:`curves` joined)."""
        return {
            **self.settings,
            "segments": len(path),
            "continuity": list(path.continuity),
            "clearance": self.clearance,
        }


def route_plan(
    sc: Scenario,
    *,
    seed: int,
    time_budget: float | None = None,
    planner: str | None = None,
) -> PlanResult:
    """Plans ``sc`` with the route stage alone: :func:`route_stage` as a :class:`PlanResult`
    (status "ok" with ``path`` set, or "infeasible" with the reason)."""
    stage = route_stage(sc, seed=seed, time_budget=time_budget, planner=planner)
    if not stage.ok:
        return PlanResult(
            stage.status, sc, stage.reason, timings=stage.timings, settings=stage.settings
        )
    path = Path(stage.curves)
    settings = stage.settings_for(path)
    return PlanResult("ok", sc, timings=stage.timings, settings=settings, route_path=path)


def route_stage(
    sc: Scenario,
    *,
    seed: int,
    time_budget: float | None = None,
    planner: str | None = None,
) -> RouteStage:
    """Plans ``sc`` with the route stage; see the module docstring.

    Args:
        sc: the scenario (validated: its scene's core, start, goal and via go to the fit and
            OMPL as they are).
        seed: the routes' seed (an int ≥ 0; with no budget the result is a pure function of
            the scenario and it).
        time_budget: seconds for the whole stage. None (default): BIT* for
            :data:`DEFAULT_ROUTE_WORK` validity checks (RRT-Connect restarts if it found
            nothing), simplified, and the fit. A number: the search
            (:func:`~opah.planning.route_search.anytime_routes`) gets all of it but what
            :func:`_fit_reserve` keeps for the fit (:func:`_fit_routes`: the optimised single
            cubics stop at 95 % of the budget with the best certified curve so far; the
            blends take milliseconds).
        planner: "rrtconnect" or "bitstar": only that OMPL planner (without a budget,
            RRT-Connect is the shortest of :data:`DEFAULT_RESTARTS` restarts).

    Returns:
        A :class:`RouteStage`: "ok" with its path, or "infeasible" with the reason when no
        certified segment fits a leg.

    Raises:
        OpahError naming ``opah[route]`` when a route is needed and OMPL is not installed,
        or naming ``start``/``goal`` when it is closer than the margin + tool radius;
        :class:`~opah.planning.ompl_route.RouteNotFound` when OMPL finds none in the budget.
    """
    t0 = time.perf_counter()
    seconds = check_budget(time_budget)  # the stage's budget (None: a fixed amount of work)
    need = sc.margin + sc.tool_radius
    check_ends(sc.obstacles, sc.start, sc.goal, need)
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
            routes, (used, budget) = _search(sc, need, slack, seed, time_budget, planner)
            timings["ompl"] = time.perf_counter() - t1
            t2 = time.perf_counter()
            segments, won, fitted = _fit_routes(sc, routes, need, slack, t0, seconds)
            settings["route"] = {
                "planner": used,
                "time_budget": budget,
                "slack": slack,
                "vertices": routes[won].tolist(),
                "routes": len(routes),
                "fitted": fitted,
            }
            timings["fit"] = time.perf_counter() - t2
    except FitError as exc:
        timings["total"] = time.perf_counter() - t0
        return RouteStage("infeasible", str(exc), settings, timings)
    # The path's certificate: every segment's, less the tool (as opah.clearance(path) gives).
    bounds = [s.bound(scene) - sc.tool_radius for s in segments]
    lower = min(bounds)
    curves = tuple(s.curve() for s in segments)
    if not lower >= sc.margin:  # pragma: no cover - every segment was certified
        reason = f"segment {int(np.argmin(bounds))} of the fitted path is closer than the margin"
        settings = RouteStage("ok", None, settings, timings, curves, lower).settings_for(
            Path(curves)
        )
        return RouteStage("infeasible", reason, settings, timings)
    timings["total"] = time.perf_counter() - t0
    log.info(
        "route: %s, %d segment(s), certified clearance %.6g, in %.3f s",
        settings["family"],
        len(curves),
        lower,
        timings["total"],
    )
    return RouteStage("ok", None, settings, timings, curves, lower)
