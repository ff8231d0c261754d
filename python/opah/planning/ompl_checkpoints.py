"""One BIT* search continued through checkpoints, its route taken at each
(:func:`checkpoint_routes`): the route stage's search under a time budget
(:func:`opah.planning.route_search.anytime_routes`), set up as every search of
:mod:`opah.planning.ompl_route` (the same space, exact checks and seeding).

OMPL's ``SimpleSetup.solve`` would drop the solutions found so far, so the planner's own
``solve`` is called again for each checkpoint; a checkpoint's route is copied and simplified
(``simplifyMax``) without touching the search's.
"""

from __future__ import annotations

import logging
import time

import numpy as np

from ..scene.scene import Scene
from .ompl_route import (
    _OMPL_SEEDING,
    RouteNotFound,
    _ompl,
    _search,
    _vertices,
    check_ends,
    ompl_seed,
    scene_bounds,
)

log = logging.getLogger(__name__)

__all__ = ["checkpoint_routes"]


def checkpoint_routes(
    scene: Scene,
    a: np.ndarray,
    b: np.ndarray,
    need: float,
    *,
    vertex_clearance: float | None,
    time_budget: float,
    seed: int,
    stream: int = 0,
    checkpoints: tuple[int, ...],
) -> list[np.ndarray]:
    """The simplified routes of one BIT* search (values already checked, as
    :func:`~opah.planning.ompl_route.route_vertices`) at each of ``checkpoints`` (its validity checks, increasing) it
    reaches within ``time_budget`` seconds, then at the end of the time; distinct, in order
    (the first the one ``route_vertices`` gives with ``work=checkpoints[0]`` and the same
    seed and stream). Raises :class:`RouteNotFound` when it has none."""
    ob, og, ou = _ompl()
    box = scene_bounds(scene, a, b)
    corner = need if vertex_clearance is None else max(vertex_clearance, need)
    check_ends(scene, a, b, need)
    ou.setLogLevel(ou.LOG_NONE)
    with _OMPL_SEEDING:
        ou.RNG.setSeed(ompl_seed(seed, stream))
        routes, counts, _ = _search(
            ob,
            og,
            scene.core,
            a,
            b,
            (need, corner),
            box,
            (time_budget, None, None),
            "bitstar",
            True,
            then=lambda og, ss, si, ends, counts: _continued(
                ob, og, ss, si, ends, counts, time_budget, checkpoints
            ),
        )
    log.info(
        "route: OMPL bitstar, %d routes at checkpoints %s, %d state and %d motion checks",
        len(routes),
        list(checkpoints),
        counts["states"],
        counts["motions"],
    )
    if not routes:
        raise RouteNotFound(
            f"route: OMPL (bitstar) found no path keeping {need:.6g} from the obstacles "
            f"within {time_budget:g} s; give it more time (--time-budget) or check the scene"
        )
    return routes


def _continued(ob, og, ss, si, ends, counts, time_budget, checkpoints):
    """One search continued through ``checkpoints`` (increasing numbers of the search's own
    validity checks) within ``time_budget`` seconds: the route at each checkpoint reached,
    copied and simplified with ``simplifyMax`` (its checks are not the search's), then the
    route at the end of the time. A checkpoint's route is the one a search stopped there
    (``work=``) gives, so a longer budget's routes include a shorter one's checkpoints."""
    end = time.perf_counter() + float(time_budget)
    simplifying = [0]  # the simplifications' checks, kept out of the search's work
    routes: list[np.ndarray] = []

    def spent() -> int:
        return counts["states"] + counts["motions"] - simplifying[0]

    def take() -> None:
        if not ss.haveExactSolutionPath():
            return
        before = counts["states"] + counts["motions"]
        t1 = time.perf_counter()
        path = og.PathGeometric(ss.getSolutionPath())
        og.PathSimplifier(si).simplifyMax(path)
        counts["simplify"] += time.perf_counter() - t1
        simplifying[0] += counts["states"] + counts["motions"] - before
        routes.append(_vertices(path, *ends))

    # The planner itself, continued: SimpleSetup.solve would drop the solutions found so far.
    ss.setup()
    planner = ss.getPlanner()
    for work in [*checkpoints, None]:
        left = end - time.perf_counter()
        if left <= 0:
            break
        stop = ob.timedPlannerTerminationCondition(left)
        if work is not None:
            stop = ob.plannerOrTerminationCondition(
                stop, ob.PlannerTerminationCondition(lambda w=work: spent() >= w)
            )
        planner.solve(stop)
        take()
        if work is not None and spent() < work:
            break  # out of time before the checkpoint: that was the route at the end
    unique: list[np.ndarray] = []
    for pts in routes:  # BIT* keeps its route until it finds a better one
        if not any(np.array_equal(pts, q) for q in unique):
            unique.append(pts)
    return unique, counts, 0.0
