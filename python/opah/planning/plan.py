"""The OPA-H planner (paper Algorithms 1–3): :func:`plan`, as five named stages.

For every candidate polygon, S pairs (λ, λ*) are drawn from the scenario's box
(:mod:`opah.engine.stream`). The stages:

1. :func:`~opah.planning.screen.screen`: the certified margin check of every curve (valid
   iff clearance ≥ margin, every obstacle counting, the polygon's own inner control points
   included), on the sweep engine, in blocks;
2. :func:`~opah.planning.rank.rank`: the best K valid pairs by OP_sum (Eq. 7), their metrics
   computed only where a certified lower bound of OP_sum lets them matter;
3. :func:`~opah.planning.certify.certify`: the certified clearance of the kept curves;
4. :func:`~opah.planning.cluster.cluster`: hierarchical clustering on the feature vectors
   (Eq. 6); pairs whose two curves share a cluster are the pair candidates;
5. :func:`~opah.planning.choose.choose`: the candidate with the least OP_sum; its member
   with the smaller OP is the optimal path (Eq. 8).

Curves are named as in the paper: polygon k (1-based) gives r_k and its partner r_{k+m},
m the number of polygons.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable

import numpy as np

from ..curve.bezier import Curve
from ..curve.path import Path
from ..engine.sweep import as_scenario
from ..errors import OpahError
from ..robot import placement_for
from .arm_stage import (
    ArmCandidate,
    ArmStageResult,
    cell_options,
    route_arm_stage,
    scene_arm_stage,
)
from .baseline import cbc_table
from .certify import certify, certify_by
from .choose import choose
from .cluster import cluster
from .diagnose import diagnose
from .families import RESOLVED_FAMILIES, chord_stage, fallback_family
from .free_family import free_reason, is_free, prefix_sweep, row_polygons
from .ompl_route import check_ends
from .plan_options import PlanOptions, with_tail
from .preload import preload_seconds
from .rank import candidates_table, rank
from .result import PlanResult
from .route import check_budget, route_stage
from .screen import screen

log = logging.getLogger(__name__)


def plan(
    scenario,
    samples: int | None = None,
    seed=None,
    refine: bool | str = False,
    progress: Callable[[int, int], None] | None = None,
    *,
    keep: int = 1000,
    clusters: int | None = None,
    distance: float | None = None,
    method: str = "ward",
    sampling: str = "uniform",
    executor=None,
    threads: int | None = None,
    arm_clearance: float | None = None,
    arm_options: dict | None = None,
    time_budget: float | None = None,
) -> PlanResult:
    """Plans the optimal path of a scenario with OPA-H.

    Args:
        scenario: a :class:`Scenario`, a path to a TOML/JSON scenario, or a dict.
        samples: (λ, λ*) pairs per polygon (default: the scenario's).
        seed: an int or a ``numpy.random.SeedSequence``; overrides the scenario's seed. The
            draws depend only on the seed, the polygon and the block
            (:mod:`opah.engine.stream`), never on threads, workers or executor.
        refine: continuous refinement of the optimal curve with scipy: True or "lambda" for λ
            on its polygon (:mod:`opah.planning.refine`), "joint" for its inner control
            points and λ together (:mod:`opah.planning.joint_refine`). Both keep a result
            only when it passes the certified margin check and lowers OP.
        progress: called as ``progress(blocks_done, blocks_total)`` as blocks complete.
        keep: the best K valid pairs by OP_sum that are clustered (clustering is O(K²)).
        clusters: the cut, as a number of clusters (default √K, see
            :func:`opah.planning.clustering.default_clusters`); or ``distance``, a linkage height.
        method: the linkage method (Ward by default).
        sampling: "uniform" (i.i.d.) or "sobol" (scrambled low-discrepancy) draws of λ.
        executor: None (this process), a ``concurrent.futures.Executor`` or a
            ``dask.distributed.Client`` (see :func:`opah.sweep`).
        threads: core threads (see :func:`opah.sweep`).
        arm_clearance: a margin (m): walk the pair candidates in OP_sum order, solve the Kinova
            Gen3's motion along each one's optimal curve and keep the first whose every link
            stays that far from the obstacles (:func:`opah.planning.arm_stage.arm_clearance_stage`,
            continuous whole-arm clearance). The candidates tried and why they failed are in
            ``settings["arm_clearance"]``, its cost in ``timings["arm_motion"]`` and
            ``timings["arm_clearance"]``; no candidate passing makes the plan infeasible.
        arm_options: keywords of the stage (robot — default the Gen3 with the scenario's
            ``tool`` —, orientation — default its ``tool_orientation``; None holds none —,
            placement — default :func:`opah.robot.placement_for` the scenario —, time_law,
            max_candidates, motion_options).
        time_budget: seconds; for the route stage, the whole stage, anytime (default: a fixed
            amount of search work, so the route is a pure function of scenario and seed).
            For a sweep, an anytime plan: the chord ("chord"/"auto") is checked first, the
            sweep then runs blocks (best polygons first) until :data:`SWEEP_SHARE` of the
            budget has passed and cancels the running ones, and the later stages work on
            the blocks that completed: the best certified result found so far. Those stages
            keep to the end of the budget too: certify takes the best kept pairs it can
            (:func:`~opah.planning.certify.certify_by`; clustering gets the same rows), the
            arm stage tries no candidate after the first once it has passed, and refine
            stops at its next iteration. ``settings["time_budget"]`` records the budget,
            whether every block ran, the (polygon, block) pairs that did and how many kept
            pairs were certified (``certified``) and the ``curves`` evaluated. The result then
            depends on timing; without a budget it is a pure function of (scenario, samples,
            seed). What the stages import on first use is imported before the clock starts
            (:mod:`opah.planning.preload`, ``timings["preload"]``).

    A scenario with ``via`` points, or without point obstacles for the paper's polygons, is
    planned by the route stage instead (:mod:`opah.planning.route`), as is an "auto" one
    whose chord and swept curves all fail the margin check: a multi-segment
    :attr:`PlanResult.path`, each segment certified; a route around the obstacles needs
    ``pip install 'opah[route]'`` (OMPL).

    Returns:
        A :class:`PlanResult`, the same for any executor. A scenario in which no pair of
        curves clears the obstacles is a result with status "infeasible", not an exception.
    """
    preloaded = 0.0
    if check_budget(time_budget) is not None:
        # What the stages import on first use, before the budget's clock starts (preload).
        preloaded = preload_seconds()
    t_start = time.perf_counter()
    sc = as_scenario(scenario)
    if samples is not None:
        sc = sc.replace(samples=samples)
    if seed is not None and not isinstance(seed, np.random.SeedSequence):
        sc = sc.replace(seed=seed)
    if isinstance(keep, bool) or not isinstance(keep, (int, np.integer)) or int(keep) < 1:
        raise OpahError(f"keep: must be an integer ≥ 1, got {keep!r}")
    if refine not in (False, True, "lambda", "joint"):
        raise OpahError(f'refine: expected False, True, "lambda" or "joint", got {refine!r}')
    o = PlanOptions(
        seed=seed,
        refine=refine,
        progress=progress,
        keep=int(keep),
        clusters=clusters,
        distance=distance,
        method=method,
        sampling=sampling,
        executor=executor,
        threads=threads,
        arm_clearance=arm_clearance,
        arm_options=cell_options(sc, arm_options),
        time_budget=time_budget,
        t_start=t_start,
        t_plan=t_start,
        preload=preloaded,
    )
    return _plan(sc, o, {})


def _plan(sc, o: PlanOptions, tail: dict, then: Callable | None = None) -> PlanResult:
    """:func:`plan` on the checked scenario ``sc``; ``tail``: settings every exit adds (what
    "auto" asked for); ``then(reason, settings, timings)``: the result instead of an
    infeasible one (the route after "auto"'s pairs)."""
    if sc.needs_route:
        return _route(sc, o, o.time_budget, tail)
    deadline = _deadline(o.t_start, o.time_budget)
    # The end of the budget: the stages after the sweep stop there with what they have.
    end = None if o.time_budget is None else o.t_start + float(o.time_budget)
    family: dict = {}
    asked = sc
    if sc.candidates in RESOLVED_FAMILIES:
        resolved = _resolve_family(sc, o, family)
        if isinstance(resolved, PlanResult):
            return resolved
        sc = resolved
    if is_free(sc):
        family.setdefault("family", "free")
    root = o.root(sc)
    timings: dict = {}
    t0 = time.perf_counter()

    def run(s):
        return screen(
            s,
            keep=o.keep,
            sampling=o.sampling,
            executor=o.executor,
            threads=o.threads,
            progress=o.progress,
            seed=root,
            deadline=deadline,
        )

    # A budget too short for the free family's first block: a partial first block.
    partial = prefix_sweep(sc, run, deadline) if deadline is not None and is_free(sc) else None
    swept = run(sc) if partial is None else partial[0]
    timings["sweep"] = time.perf_counter() - t0
    settings = {
        "samples": sc.samples,
        "seed": swept.seed,
        "keep": o.keep,
        "clusters": o.clusters,
        "distance": o.distance,
        "method": o.method,
        "sampling": o.sampling,
        "curves": 2 * sc.samples * len(sc.index_pairs()),
        "evaluated_pairs": swept.stats["evaluated_pairs"],
        "block_size": swept.block_size,
        **family,
    }
    if o.time_budget is not None:
        settings["time_budget"] = {
            "seconds": float(o.time_budget),
            "complete": bool(swept.stats["complete"]),
            "blocks": len(swept.stats["done"]),
            "blocks_total": swept.stats["blocks"],
            "done": [list(kb) for kb in swept.stats["done"]],
            # The curves of the blocks that completed (two per pair): what was evaluated.
            "curves": 2 * _rows_done(sc.samples, swept.block_size, swept.stats["done"]),
        }
        if partial is not None and partial[1] < sc.samples:  # the first samples of block 0
            n, total = partial[1], -(-sc.samples // swept.block_size)
            settings["time_budget"].update(
                complete=False, partial=n, curves=2 * n, blocks=0, blocks_total=total
            )
    c, best = swept.counts, swept.best
    if c is None or best is None:  # screen() always asks for both reducers
        raise AssertionError("screen() returned no counts or no best pairs")
    log.info(
        "screen: %s curves, %s valid pairs, kept the best %d, in %.2f s",
        f"{settings['curves']:,}",
        f"{int(c.valid_pairs.sum()):,}",
        len(best),
        timings["sweep"],
    )
    cbc = cbc_table(sc)
    counts = {"valid_curves": c.valid_curves.copy(), "valid_pairs": c.valid_pairs.copy()}
    auto = family.get("candidates") == "auto"

    def finish(status: str, reason: str | None = None, **parts) -> PlanResult:
        """The one PlanResult of this plan, built at its exit."""
        if status == "infeasible" and is_free(sc) and auto:
            return _after_free(asked, o, reason or "infeasible")
        if status == "infeasible" and then is not None:
            return then(reason, settings, timings)
        done = o.total(timings)
        if reason is None:
            log.info("plan: %s in %.2f s", status, done["total"])
        else:
            log.info("%s: %s", status, reason)
        table = cbc
        if is_free(sc) and parts.get("pair") is not None:  # the CBC of the chosen polygon
            table = cbc_table(sc, parts["pair"].best.control_points[None])
        return PlanResult(
            status,
            sc,
            reason,
            cbc=table,
            counts=counts,
            timings=done,
            settings=with_tail(settings, tail, sc),
            **parts,
        )

    if len(best) == 0 and o.time_budget is not None and not swept.stats["done"]:
        why = (
            f"the time budget of {o.time_budget:g} s ran out before any block of the sweep "
            "completed; give more time or fewer samples"
        )
        return finish("infeasible", why)
    if len(best) == 0:
        n = None if partial is None else partial[1]
        why = free_reason(sc, n) if is_free(sc) else diagnose(sc, root, o.sampling)
        return finish("infeasible", why)

    ranked = rank(best)
    # The free family: each kept pair's own polygon, regenerated from its sample index.
    polys = row_polygons(sc, ranked.sample, root, o.sampling, swept.block_size)
    t1 = time.perf_counter()
    if end is None:
        clear, partner_clear = certify(sc, ranked, polys)
    else:  # the best pairs that the budget lets certify and cluster
        n, clear, partner_clear = certify_by(sc, ranked, polys, end)
        settings["time_budget"]["certified"] = n
        ranked = ranked.rows(0, n)
        polys = None if polys is None else polys[:n]
    t2 = time.perf_counter()
    timings["certify"] = t2 - t1
    log.info("certify: the clearance of %d kept curves in %.2f s", 2 * len(ranked), t2 - t1)
    labels, partner_labels, link = cluster(
        ranked, method=o.method, clusters=o.clusters, distance=o.distance
    )
    timings["clustering"] = time.perf_counter() - t2
    is_cand = labels == partner_labels
    table = candidates_table(ranked, clear, partner_clear, labels, partner_labels, is_cand, polys)
    log.info(
        "cluster: %d curves into %d clusters, %d pair candidates, in %.2f s",
        2 * len(ranked),
        len(np.unique(np.concatenate([labels, partner_labels]))),
        int(is_cand.sum()),
        timings["clustering"],
    )
    row = None
    if o.arm_clearance is not None:
        stage = _arm_stage(sc, table, o.arm_clearance, o.arm_options, polys, end)
        timings.update(stage.timings)
        settings["arm_clearance"] = stage.to_dict()
        if stage.chosen is None:
            why = (
                stage.reason()
                if stage.attempts
                else "no pair candidate to check for whole-arm clearance"
            )
            return finish("infeasible", why, candidates=table, linkage=link)
        row = stage.chosen
    pair = choose(sc, table, row=row, polygons=polys)
    if pair is None:
        why = (
            f"none of the {len(ranked)} best valid pairs has both curves in one cluster at the cut; "
            "use fewer clusters (--clusters) or a larger distance"
        )
        return finish("infeasible", why, candidates=table, linkage=link)
    log.info(
        "choose: polygon %d, OP_sum %.6g (OP %.6g and %.6g)",
        pair.polygon + 1,
        pair.op_sum,
        pair.op,
        pair.partner_op,
    )
    refinement = None
    if o.refine and deadline is not None and time.perf_counter() > deadline:
        settings["refine"] = "skipped: the time budget was spent"
    elif o.refine:
        # Lazy: opah.planning.refine imports scipy.optimize (about 0.5 s on top of `import opah`),
        # which only refine=True needs.
        from .refine import refine as refine_fn

        if o.refine == "joint":
            from .joint_refine import refine_joint as refine_fn

        t3 = time.perf_counter()
        refinement = refine_fn(sc, pair.best, deadline=end)
        timings["refinement"] = time.perf_counter() - t3
    return finish("ok", pair=pair, candidates=table, linkage=link, refinement=refinement)


def _after_free(asked, o: PlanOptions, reason: str) -> PlanResult:
    """ "auto" when no free polygon clears: the paper's pairs over the point obstacles (and
    the route stage when no pair clears either), else the route stage."""
    log.info("no free polygon clears (%s); trying the next family", reason)
    tail = {"candidates": "auto", "free": reason}
    budget = o.left(1e-3)
    nxt = fallback_family(asked)
    if nxt is None:
        return _route(asked, o, budget, tail)
    then = None
    if o.arm_clearance is None and _ends_problem(asked) is None:

        def then(why, settings: dict, timings: dict) -> PlanResult:
            swept = {"family": nxt.candidates, "curves": settings["curves"], "valid_pairs": 0}
            return _route_after_sweep(asked, o, why or "no pair clears", swept, timings, tail)

    return _plan(nxt, o.restarted(budget), tail, then)


def _rows_done(samples: int, block_size: int, done) -> int:
    """The pairs of the (polygon, block) pairs ``done`` (a polygon's last block may be short)."""
    return sum(min(block_size, samples - b * block_size) for _, b in done)


#: The share of a time budget the sweep may use; certify, clustering and choice follow.
SWEEP_SHARE = 0.8


def _deadline(t_start: float, budget) -> float | None:
    if check_budget(budget) is None:
        return None
    return t_start + SWEEP_SHARE * float(budget)


def _ends_problem(sc) -> str | None:
    """Why no route can start or end where ``sc`` asks (its start or goal closer than the
    margin + tool radius to an obstacle), or None."""
    try:
        check_ends(sc.obstacles, sc.start, sc.goal, sc.margin + sc.tool_radius)
    except OpahError as exc:
        return str(exc)
    return None


def _route_after_sweep(asked, o: PlanOptions, why: str, swept: dict, timings: dict, tail: dict):
    """ "auto" when neither the chord nor any curve of the swept families clears: the route
    stage plans ``asked`` around the obstacles, within what is left of the budget (at least a
    tenth of it). ``settings["swept"]`` records what the sweep tried and why it found
    nothing."""
    log.info("no swept curve clears (%s); planning a route", why)
    budget = None if o.time_budget is None else o.left(0.1 * float(o.time_budget))
    settings = {
        "candidates": asked.candidates,
        "curves": swept["curves"],
        "swept": {**swept, "reason": why},
    }
    return _route(asked, o, budget, tail, settings, {"sweep": timings["sweep"]})


def _route(sc, o: PlanOptions, budget, tail: dict, settings=None, timings=None) -> PlanResult:
    """The route stage's result (:func:`opah.planning.route.route_stage`) within ``budget``,
    its path checked for whole-arm clearance when the plan asks; a route the arm cannot
    follow clear is infeasible, with the reason. ``settings``, ``timings``: what an earlier
    stage adds."""
    stage = route_stage(sc, seed=sc.seed, time_budget=budget)
    status, reason = stage.status, stage.reason
    clock = dict(stage.timings)
    arm = None
    if stage.ok and o.arm_clearance is not None:
        options = dict(o.arm_options)
        options.setdefault("placement", placement_for(sc))
        arm = route_arm_stage(stage.curves, sc.obstacles, o.arm_clearance, **options)
        clock.update(arm.timings)
        if arm.chosen is None:
            why = arm.attempts[0]["reason"]
            margin = o.arm_clearance * 1e3
            status, reason = (
                "infeasible",
                f"the arm cannot follow the route {margin:.1f} mm clear: {why}",
            )
    path = Path(stage.curves) if stage.ok else None
    out = stage.settings if path is None else stage.settings_for(path)
    if arm is not None:
        out = {**out, "arm_clearance": arm.to_dict()}
    out = {**out, **(settings or {})}
    clock.update(timings or {})
    return PlanResult(
        status,
        sc,
        reason,
        timings=o.total(clock),
        settings=with_tail(out, tail, sc),
        route_path=path if status == "ok" else None,
    )


def _resolve_family(sc, o: PlanOptions, family: dict):
    """ "chord" and "auto" (:mod:`opah.planning.families`): the chord's result when it is the
    answer (or when nothing else may be tried), else the scenario to sweep; ``family`` gets
    the settings that say what was asked and what won."""
    settings = {"candidates": sc.candidates, "keep": o.keep, "samples": sc.samples, "seed": sc.seed}

    arm: Callable | None = None
    if o.arm_clearance is not None:
        margin = o.arm_clearance

        def arm(csc, table, timings, settings):
            stage = _arm_stage(csc, table, margin, o.arm_options)
            timings.update(stage.timings)
            settings["arm_clearance"] = stage.to_dict()
            why = stage.reason() if stage.attempts else "the chord fails the arm check"
            return stage.chosen, why

    chord = chord_stage(sc, settings, arm)
    if chord.won or sc.candidates != "auto":
        result = chord.result(o.total(chord.timings))
        log.info("plan: the chord, %s in %.4f s", result.status, result.timings["total"])
        return result
    log.info("the chord is blocked (%s); sweeping the 'free' family", chord.reason)
    family.update(candidates=sc.candidates, family="free")
    return sc.replace(candidates="free")


def _arm_stage(sc, table, margin: float, options: dict, rows=None, end=None) -> ArmStageResult:
    """Runs the whole-arm stage on the pair candidates of ``table``, in OP_sum order;
    ``rows`` (K, 4, 3): each row's own polygon (the free family); past ``end`` (a time
    budget's, a ``time.perf_counter()`` value) no further candidate is tried after the
    first."""
    polys = sc.polygons()

    def candidates():
        for n, i in enumerate(np.flatnonzero(table.is_candidate)):
            if n and end is not None and time.perf_counter() > end:
                return
            k = int(table.polygon[i])
            a, b = table.shape[i], table.partner_shape[i]
            best = a if table.op[i] <= table.partner_op[i] else b
            p = polys[k] if rows is None else rows[i]
            curve = Curve.of_checked(p, best, "any")  # the table's λ and polygons are checked
            yield ArmCandidate(int(i), k, float(table.op_sum[i]), curve)

    options = dict(options)
    options.setdefault("placement", placement_for(sc))
    return scene_arm_stage(candidates(), sc.obstacles, margin, **options)
