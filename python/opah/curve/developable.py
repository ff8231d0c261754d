"""Developable partners: the curve that differs from a given one in a single λ, and the search
for the best such partner (paper §5, docs/design.md §3).

Changing exactly one shape parameter λ_k moves every point of the curve along the fixed edge
E_k of its polygon, so the ruled surface between the curve and its partner is a generalised
cylinder: developable exactly. :func:`best_developable_partner` searches the single-λ
changes for the one that minimises an objective among those a feasibility test accepts.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .._validate import positive
from ..errors import NonFiniteError, OpahError
from .bezier import Curve
from .shape import PAPER_BOX, ShapeBox
from .surface import RuledSurface

__all__ = ["DevelopablePartner", "best_developable_partner", "developable_partner"]


def _curve(c, name: str) -> Curve:
    if not isinstance(c, Curve):
        raise OpahError(f"{name}: expected an opah.Curve, got {type(c).__name__}")
    return c


def _index(index) -> int:
    if (
        isinstance(index, bool)
        or not isinstance(index, (int, np.integer))
        or index not in (1, 2, 3)
    ):
        raise OpahError(f"index: expected the shape parameter number 1, 2 or 3, got {index!r}")
    return int(index)


def developable_partner(
    curve: Curve, index: int, value: float, *, domain: str | None = None
) -> Curve:
    """The curve that differs from ``curve`` only in λ_index; its ruled surface is developable.

    Args:
        curve: an :class:`opah.Curve`.
        index: 1, 2 or 3 — which shape parameter changes.
        value: the new λ_index, finite and ≠ the current one.
        domain: the domain of the new curve (as for :class:`Curve`); default ``curve.domain``.

    Returns:
        A Curve on the same control points.

    Why the surface is developable (docs/design.md §3): r is affine in λ,
    r(t; λ) = CBC(t) + Σ_k λ_k w_k(t) E_k with E_1 = P1 - P0, E_2 = P2 - P1, E_3 = P3 - P2, so
    d(t) = r_B - r_A = Δλ_k w_k(t) E_k with one fixed vector E_k. Then d' = Δλ_k w_k' E_k is
    parallel to d, d × d' = 0 and Δ = det[r_A', d, d'] ≡ 0: every ruling is parallel to E_k
    (a generalised cylinder), which unrolls onto a plane. Changing two or three parameters
    mixes two or three directions and gives Δ ≠ 0 in general (paper Fig. 15).

    Raises:
        OpahError (bad ``index``, ``value`` equal to the current λ_index), NonFiniteError
        (``value`` NaN/inf), DomainError (the new λ outside ``domain``).
    """
    c = _curve(curve, "curve")
    k = _index(index)
    try:
        x = float(value)
    except (TypeError, ValueError, OverflowError):
        raise OpahError(f"value: expected a float64 number, got {value!r}") from None
    if not math.isfinite(x):
        raise NonFiniteError(f"value: {x} is not finite")
    shape = list(c.shape)
    if shape[k - 1] == x:
        raise OpahError(
            f"value: λ{k} of curve is already {x}; a partner must differ in λ{k} "
            "(else d ≡ 0 and there is no surface)"
        )
    shape[k - 1] = x
    return Curve(c.control_points, shape, domain=domain or c.domain)


@dataclass(frozen=True)
class DevelopablePartner:
    """The result of :func:`best_developable_partner`.

    Attributes:
        original: the curve r_A the search started from.
        curve: the partner r_B (λ_index = value, the other two λ as in ``original``).
        index: which λ changed (1, 2 or 3).
        value: the partner's λ_index.
        objective: objective(curve).
        evaluations: how many partners the search built and scored.
    """

    original: Curve
    curve: Curve
    index: int
    value: float
    objective: float
    evaluations: int

    def surface(self) -> RuledSurface:
        """The developable ruled surface between ``original`` (v = 0) and ``curve`` (v = 1)."""
        return RuledSurface(self.original, self.curve)


def best_developable_partner(
    curve: Curve,
    objective: Callable[[Curve], float],
    feasible: Callable[[Curve], bool] | None = None,
    *,
    box=PAPER_BOX,
    samples: int = 64,
    seed: int = 0,
    min_gap: float = 0.1,
    indices=(1, 2, 3),
    refine: bool = True,
    domain: str | None = None,
) -> DevelopablePartner | None:
    """The one-parameter partner of ``curve`` with the least ``objective`` among feasible ones.

    Candidates differ from ``curve`` in exactly one λ_k, k ∈ ``indices``, with the new value
    strictly inside ``box`` and at least ``min_gap`` away from the curve's own λ_k (a partner
    arbitrarily close to the curve would give a surface of vanishing width; ``min_gap=0``
    only excludes the value itself). Every such surface is developable
    (:func:`developable_partner`).

    Search, per index: a shifted lattice of ``samples`` values across the box (the shift drawn
    from ``seed``, so the result depends only on the inputs and the seed); then, if ``refine``,
    scipy's bounded Brent (``minimize_scalar(method="bounded")``) between the neighbours of up
    to three best grid local minima, infeasible values penalised; a refined value is kept only
    if it is feasible and better. Ties go to the smaller index, then the smaller value.

    Args:
        curve: the chosen curve r_A.
        objective: curve → float, smaller is better (e.g. the planner's OP). +inf counts as
            infeasible; NaN raises NonFiniteError.
        feasible: curve → bool (e.g. a clearance check); None accepts every curve.
        box: a ShapeBox (or [[l1, l2, l3], [h1, h2, h3]]) bounding the new value.
        samples: lattice size per index, ≥ 1.
        seed: seed of the lattice shift.
        min_gap: the excluded half-width around the own value, λ units, ≥ 0.
        indices: which λ_k may change.
        refine: run the bounded 1-D refinement.
        domain: domain of the partners (default ``curve.domain``).

    Returns:
        A :class:`DevelopablePartner`, or None when no candidate is feasible.
    """
    c = _curve(curve, "curve")
    if not callable(objective):
        raise OpahError(f"objective: expected a callable curve -> float, got {objective!r}")
    if feasible is not None and not callable(feasible):
        raise OpahError(f"feasible: expected a callable curve -> bool or None, got {feasible!r}")
    box = ShapeBox.coerce(box)
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 1:
        raise OpahError(f"samples: expected an integer ≥ 1, got {samples!r}")
    gap = positive(min_gap, "min_gap", allow_zero=True)
    try:
        ks = sorted({_index(k) for k in indices})
    except TypeError:
        raise OpahError(f"indices: expected some of 1, 2, 3, got {indices!r}") from None
    rng = np.random.default_rng(seed)
    cache: dict[tuple[int, float], float] = {}

    def score(k: int, x: float) -> float:
        key = (k, float(x))
        if key not in cache:
            p = developable_partner(c, k, x, domain=domain)
            if feasible is not None and not feasible(p):
                cache[key] = math.inf
            else:
                f = float(objective(p))
                if math.isnan(f):
                    raise NonFiniteError(f"objective: returned NaN for the curve with λ{k} = {x}")
                cache[key] = f
        return cache[key]

    best: tuple[float, int, float] | None = None
    edges = np.diff(c.control_points, axis=0)
    for k in ks:
        if not np.any(edges[k - 1]):
            continue  # P_{k-1} = P_k: λ_k does not move the curve, d ≡ 0, no surface
        lo, hi, own = box.low[k - 1], box.high[k - 1], c.shape[k - 1]
        u = float(rng.random()) or 0.5
        xs = lo + (hi - lo) * (np.arange(samples) + u) / samples
        xs = np.clip(xs, np.nextafter(lo, hi), np.nextafter(hi, lo))
        allowed = (np.abs(xs - own) >= gap) & (xs != own)
        fs = np.array([score(k, x) if ok else math.inf for x, ok in zip(xs, allowed, strict=True)])
        finite_f = fs[np.isfinite(fs)]
        if finite_f.size == 0:
            continue
        found = [(float(fs[i]), k, float(xs[i])) for i in np.flatnonzero(np.isfinite(fs))]
        if refine:
            found += _refine(k, xs, fs, lo, hi, own, gap, score, finite_f)
        cand = min(found)
        best = cand if best is None or cand < best else best
    if best is None:
        return None
    f, k, x = best
    return DevelopablePartner(
        original=c,
        curve=developable_partner(c, k, x, domain=domain),
        index=k,
        value=x,
        objective=f,
        evaluations=len(cache),
    )


def _refine(k, xs, fs, lo, hi, own, gap, score, finite_f) -> list[tuple[float, int, float]]:
    """Bounded Brent around the best grid local minima of one index; feasible improvements."""
    # Lazy: scipy.optimize adds about 0.5 s to `import opah`; only this search needs it.
    from scipy.optimize import minimize_scalar

    n = len(xs)
    padded = np.concatenate([[math.inf], fs, [math.inf]])
    minima = [
        i for i in range(n) if np.isfinite(fs[i]) and fs[i] <= padded[i] and fs[i] <= padded[i + 2]
    ]
    minima = sorted(minima, key=lambda i: (fs[i], i))[:3]
    top = float(np.max(finite_f))
    penalty = top + 1.0 + abs(top)  # worse than any feasible grid value: Brent stays away
    out = []
    for i in minima:
        a = xs[i - 1] if i > 0 else np.nextafter(lo, hi)
        b = xs[i + 1] if i < n - 1 else np.nextafter(hi, lo)
        if xs[i] > own:
            a = max(a, own + gap)
        else:
            b = min(b, own - gap)
        if not b > a:
            continue

        def f(x, k=k):
            if x == own:
                return penalty
            v = score(k, x)
            return v if math.isfinite(v) else penalty

        res = minimize_scalar(
            f, bounds=(a, b), method="bounded", options={"xatol": 1e-8 * (hi - lo)}
        )
        x = float(res.x)
        if x != own and abs(x - own) >= gap and lo < x < hi:
            v = score(k, x)
            if math.isfinite(v):
                out.append((v, k, x))
    return out
