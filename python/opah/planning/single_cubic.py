"""One shape-parameter cubic from a route's start to its goal, optimised for ∫κ² ds under
the certified clearance (the route stage's alternative to the blends of
:mod:`opah.planning.fit`): :func:`fit_single` (a :class:`opah.scene.Scene`, → a curve) and
:func:`single_segment` (the scene's core, → a :class:`~opah.planning.fit.Segment`).
"""

from __future__ import annotations

import math
import time

import numpy as np

from .. import _core
from ..errors import OpahError
from ..scene.scene import Scene
from .fit import Segment

__all__ = [
    "QUICK_ABANDON",
    "QUICK_EVALUATIONS",
    "SINGLE_EVALUATIONS",
    "fit_single",
    "single_segment",
]


def _polyline_point(pts: np.ndarray, frac: float) -> np.ndarray:
    ell = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    cum = np.concatenate([[0.0], np.cumsum(ell)])
    s = frac * cum[-1]
    i = int(np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(ell) - 1))
    return pts[i] + (s - cum[i]) / ell[i] * (pts[i + 1] - pts[i])


def _least_squares_inner(pts: np.ndarray, vertices: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """P1, P2 of the cubic Bézier (λ = 0) from pts[0] to pts[-1] nearest the polyline pts, in
    the least-squares sense at 64 points of it spaced by arc length (or, with ``vertices``, at
    its inner vertices, at their arc-length fractions: through them when there are ≤ 2)."""
    ell = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    if vertices:
        u = np.cumsum(ell)[:-1] / ell.sum()
        samples = pts[1:-1]
    else:
        u = np.linspace(0.0, 1.0, 64)
        samples = np.array([_polyline_point(pts, f) for f in u])
    b = np.stack([(1 - u) ** 3, 3 * (1 - u) ** 2 * u, 3 * (1 - u) * u**2, u**3], axis=1)
    rhs = samples - np.outer(b[:, 0], pts[0]) - np.outer(b[:, 3], pts[-1])
    sol, *_ = np.linalg.lstsq(b[:, 1:3], rhs, rcond=None)
    return sol[0], sol[1]


def _nlopt():
    try:
        import nlopt
    except ImportError:
        raise OpahError(
            "route: fitting a route needs NLopt, which is not installed: pip install 'opah[route]'"
        ) from None
    return nlopt


#: How much longer (× the route's length) than the kept curve's bound the optimiser may go.
_LOOSE = 0.05
#: Evaluations NLopt's COBYLA may spend from one start of :func:`fit_single`.
SINGLE_EVALUATIONS = 300
#: ``quick`` (a short time budget's fit): the evaluations of the first phase and of the
#: second. On the routes of the five shipped scenes at a 0.05 s budget (10 seeds each) the
#: cubics came out as short as with :data:`SINGLE_EVALUATIONS` in both (medians within
#: 0.5 %, shelf 0.6959 against 0.6960) in 180 evaluations instead of 600.
QUICK_EVALUATIONS = (120, 60)
#: ``quick``: a start that has evaluated no certified curve after this many evaluations is
#: given up (on the same routes every start that gave one had it within 24; the others ran
#: to the end for nothing).
QUICK_ABANDON = 40


def fit_single(
    points,
    scene: Scene,
    clearance_needed: float,
    *,
    stretch: float = 1.01,
    deadline: float | None = None,
    evaluations: int = SINGLE_EVALUATIONS,
):
    """One shape-parameter cubic from the route's start to its goal, or None.

    Variables: the inner control points and λ (9). Starts, in turn until one ends with a
    certified curve: the cubic Bézier through (nearest, in least squares) the route's inner
    vertices, the cubic nearest the whole route, the route's points at 1/3 and 2/3 (λ = 0
    in each). From each, NLopt's COBYLA (derivative-free, deterministic, compiled; at most
    ``evaluations`` evaluations) minimises ∫κ² ds subject to a certified clearance
    (:func:`opah.clearance`) ≥ ``clearance_needed`` and a length ≤ (``stretch`` + 0.05) × the
    route's length (a looser bound than the kept curve's: held to the tight one from an
    infeasible start, COBYLA often ends with nothing), with λ1 ∈ [−2.9, 1], λ2 ∈ [−2, 2], λ3 ∈ [−1, 2.9] and the points within the
    route's box grown by its length. The curve returned is the smoothest *evaluated* curve
    that is certified and at most ``stretch`` × the route's length (each evaluation is the certificate itself), so it is
    certified whatever the optimiser's last step; None when no start gives one, or when
    ``deadline`` (a ``time.perf_counter()`` value) passes first.

    (scipy's COBYLA would do the same; since scipy 1.16 it runs in Python, and its own
    bookkeeping cost 15–30× the whole NLopt fit on the shipped scenes.)
    :func:`single_segment` on ``scene``'s core, as a :class:`opah.Curve`.
    """
    pts = np.asarray(points, dtype=np.float64)
    seg = single_segment(
        pts,
        scene.core,
        float(clearance_needed),
        stretch=stretch,
        deadline=deadline,
        evaluations=evaluations,
    )
    return None if seg is None else seg.curve()


def single_segment(
    pts: np.ndarray,
    scene: _core.SceneCore,
    clearance_needed: float,
    *,
    stretch: float = 1.01,
    deadline: float | None = None,
    evaluations: int = SINGLE_EVALUATIONS,
    shortest: bool = False,
    quick: bool = False,
) -> Segment | None:
    """The segment of :func:`fit_single` for the route ``pts`` (n, 3) float64 and the scene's
    core ``scene``.

    ``shortest``: first the shortest certified cubic (COBYLA on the length, from the same
    starts), then the smoothest certified cubic at most ``stretch`` × *its* length (from it
    first): a route longer than the shortest path (a search stopped early) no longer sets
    the length. Either phase keeps only certified curves; the second's is returned when it
    finds one, else the first's.

    ``quick`` (for a short time budget; ``evaluations`` is then ignored): the shortest
    cubic's phase moves the control points only, λ held at the start's (6 variables, which
    COBYLA shortens in fewer steps), each phase has its :data:`QUICK_EVALUATIONS`, and a
    start is given up after :data:`QUICK_ABANDON` evaluations without a certified curve.
    The curve returned is certified and within its length bound either way."""
    nlopt = _nlopt()
    first_evals, second_evals = QUICK_EVALUATIONS if quick else (evaluations, evaluations)
    abandon = QUICK_ABANDON if quick else None
    ell = float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())
    p1, p2 = _least_squares_inner(pts)
    q1, q2 = _least_squares_inner(pts, vertices=True)
    starts = [
        np.concatenate([q1, q2, np.zeros(3)]),
        np.concatenate([p1, p2, np.zeros(3)]),
        np.concatenate([_polyline_point(pts, 1 / 3), _polyline_point(pts, 2 / 3), np.zeros(3)]),
    ]
    if not shortest:
        return _optimise(
            nlopt,
            pts,
            scene,
            clearance_needed,
            starts,
            stretch * ell,
            ell,
            "energy",
            deadline,
            first_evals,
            abandon=abandon,
        )
    short = _optimise(
        nlopt,
        pts,
        scene,
        clearance_needed,
        starts,
        np.inf,
        ell,
        "length",
        deadline,
        first_evals,
        abandon=abandon,
        free_shape=not quick,
    )
    if short is None:
        return None
    cp = short.control_points
    first = np.concatenate([cp[1], cp[2], np.asarray(short.shape)])
    smooth = _optimise(
        nlopt,
        pts,
        scene,
        clearance_needed,
        [first],
        stretch * short.length(),
        ell,
        "energy",
        deadline,
        second_evals,
        abandon=abandon,
    )
    return short if smooth is None else smooth


def _optimise(
    nlopt,
    pts,
    scene,
    clearance_needed,
    starts,
    limit,
    ell,
    objective,
    deadline,
    evaluations,
    *,
    abandon: int | None = None,
    free_shape: bool = True,
) -> Segment | None:
    """The best certified segment COBYLA evaluates from the first of ``starts`` that gives
    one: ``objective`` "energy" (∫κ² ds, length ≤ ``limit``) or "length". ``abandon``: give
    a start up after that many evaluations without a certified segment; ``free_shape``
    False: λ stays at the start's (the variables are the two inner points)."""
    a, b = pts[0], pts[-1]
    box = np.stack([pts.min(0) - ell, pts.max(0) + ell])
    lower = np.concatenate([box[0], box[0], [-2.9, -2.0, -1.0]])
    upper = np.concatenate([box[1], box[1], [1.0, 2.0, 2.9]])
    memo: dict[bytes, tuple] = {}
    best: list = [None, np.inf]  # the best certified segment of this start, its objective
    loose = _LOOSE if math.isfinite(limit) else 0.0
    n = 9 if free_shape else 6
    shape = np.zeros(3)  # λ when it is held (the start's)
    given_up = [False]

    def evaluate(x) -> tuple:
        # (objective, clearance shortfall, length excess), NLopt's form (feasible: ≤ 0).
        if deadline is not None and time.perf_counter() > deadline:
            raise nlopt.ForcedStop
        key = x.tobytes()
        if key not in memo:
            if abandon is not None and best[0] is None and len(memo) >= abandon:
                given_up[0] = True
                raise nlopt.ForcedStop
            try:
                c = Segment.of(np.array([a, x[0:3], x[3:6], b]), x[6:] if free_shape else shape)
            except OpahError:
                memo[key] = (1e6, 1.0, 1.0)
            else:
                length = c.length()
                e = c.energy() * ell if objective == "energy" else length / ell
                gap = (clearance_needed - c.bound(scene)) / ell
                over = (length - limit) / ell if math.isfinite(limit) else -1.0
                # The optimiser's length bound is looser than the one a kept curve meets:
                # held to ``limit`` from an infeasible start it often ends nowhere.
                memo[key] = (e, gap, over - loose)
                if gap <= 0.0 and over <= 0.0 and e < best[1]:
                    best[:] = [c, e]
        return memo[key]

    for x0 in starts:
        shape[:] = x0[6:]
        memo.clear()  # (each start's count; its keys are its own points)
        given_up[0] = False
        opt = nlopt.opt(nlopt.LN_COBYLA, n)
        opt.set_lower_bounds(lower[:n])
        opt.set_upper_bounds(upper[:n])
        opt.set_min_objective(lambda x, grad: evaluate(x)[0])
        opt.add_inequality_constraint(lambda x, grad: evaluate(x)[1], 0.0)
        opt.add_inequality_constraint(lambda x, grad: evaluate(x)[2], 0.0)
        opt.set_initial_step(np.concatenate([np.full(6, 0.02 * ell), np.full(3, 0.1)])[:n])
        opt.set_maxeval(int(evaluations))
        opt.set_ftol_rel(1e-9)
        best[:] = [None, np.inf]
        out_of_time = False
        try:
            opt.optimize(np.clip(x0[:n], lower[:n], upper[:n]))
        except nlopt.ForcedStop:
            out_of_time = not given_up[0]
        except nlopt.RoundoffLimited:
            pass  # the best certified curve so far stands
        if best[0] is not None:
            # The next starts only when this one found nothing.
            if not best[0].bound(scene) >= clearance_needed:  # pragma: no cover - certified
                raise AssertionError("fit_single: an uncertified curve was kept")
            return best[0]
        if out_of_time:
            return None
    return None
