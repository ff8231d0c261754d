"""Certified λ-cells: one clearance check decides every curve whose λ lies in a box.

The curve is affine in λ (the basis of paper Eq. 1 is): for λ in a box of centre c and
half-widths h (3,),

    r(t; λ) − r(t; c) = Σ_k (λ_k − c_k) w_k(t) (P_k − P_{k−1}),
    w_1 = s³t,  w_2 = 3/2 s²t²,  w_3 = s t³  (s = 1 − t),

so every such curve stays within D = sup over t and the box of that offset's norm from the
centre's curve (:func:`offset_bound`). If the centre's certified clearance is at least
margin + D + 2G, every curve of the box is clear by at least margin + G; if it is below
margin − D − G, every curve misses the margin by at least G. A sweep then needs no check of
its own for the curves in such a box.

Same verdicts as the per-curve check. G = 1e-6 × the polygon's size, 1000 × the per-curve
check's tolerance, raised to :data:`ULPS` units in the last place of the largest quantity
compared (margin + ρ + D): at a margin of 1e15 on a 10-unit polygon, 1e-6 × 10 is below half
an ulp of the margin, so margin − G would round to the margin and a blocked cell would read
as clear. With G that large, every sum and difference below keeps its sign after rounding. A curve clear by margin + G is always reported valid by the per-curve
check: on a piece of width w its lower bound is within w²·max||r''||/4 (plus rounding) of
the truth, so no piece narrower than w* = √(4G / max||r''||) is split, and the check visits
fewer than 4 / w* pieces — the cells are used only on polygons where that is within the
check's work cap and depth cap (:data:`MAX_PIECES`, :data:`MAX_DEPTH`). A curve that misses
the margin by G is reported invalid by any certified check. So a sweep's results do not
change; only its time does.

The cells form an adaptive grid: a coarse grid of the λ box, whose undecided cells are split
into 8, down to a resolution set by the number of curves (a cell is worth a check when it
holds a few curves). The grid depends only on the polygon, the scenario and the number of
samples per polygon, so it is the same in every worker.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _core
from ..curve.bezier import basis
from ..scene.clearance import batch_clearance

# The per-curve check's caps (rust/core/src/scene/clearance.rs: MAX_PIECES, MAX_DEPTH).
MAX_PIECES = 1 << 16
MAX_DEPTH = 52

GAP = 1e-6  # G as a fraction of the polygon's size
ULPS = 16  # G is at least this many ulps of the largest quantity compared
WIDTH_SLACK = 1e-9  # λ within this fraction of h outside a cell (rounding of its index)
CURVES_PER_CELL = 4  # the finest cells hold about this many curves
COARSE = 8  # cells per axis of the first grid
FINEST = 64  # at most this many per axis (64³ cells: 256 KiB of verdicts)

UNDECIDED, CLEAR, BLOCKED = 0, 1, 2

# Off: every curve gets its own check (the tests compare both ways).
ENABLED = True


def _finest(curves: int) -> int:
    """Cells per axis of the finest grid for ``curves`` curves in the box."""
    finest = 1
    while finest < FINEST and (2 * finest) ** 3 * CURVES_PER_CELL <= curves:
        finest *= 2
    return finest


def worth_building(curves: int) -> bool:
    """False when :meth:`ClearCells.build` returns None for ``curves`` curves whatever the
    polygon (too few curves to fill the coarsest useful grid)."""
    return ENABLED and _finest(curves) >= 4


_T = np.linspace(0.0, 1.0, 2001)
_S = 1.0 - _T
_W = np.stack([_S**3 * _T, 1.5 * _S**2 * _T**2, _S * _T**3], axis=1)  # (2001, 3) w_k(t)
_W_SLOPE = np.array([1.0, np.sqrt(3) / 6, 1.0])  # max_t |w_k'(t)|


def offset_bound(control_points: np.ndarray, half_widths: np.ndarray) -> float:
    """D: a bound of ||r(t; λ) − r(t; c)|| over t ∈ [0, 1] and the box |λ − c| ≤ h.

    The offset Σ_k (λ_k − c_k) w_k(t) (P_k − P_{k−1}) is convex in λ, so its sup is at a
    corner of the box; over t it is taken on a grid of 2001 points plus the grid's
    Lipschitz allowance (L Δt / 2, L = Σ_k h_k max|w_k'| ||P_k − P_{k−1}||), so D is
    certified and within a few parts in 10⁴ of the sup.

    Args:
        control_points: (4, 3) P0..P3.
        half_widths: (3,) h ≥ 0.

    >>> p = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    >>> d = offset_bound(p, np.array([1.0, 0.0, 0.0]))  # the sup: max_t s³t = 27/256
    >>> round(float(d - 27 / 256), 7)  # plus the allowance L Δt / 2, L = max|w_1'| = 1
    0.00025
    """
    legs = np.diff(np.asarray(control_points, dtype=np.float64), axis=0)  # (3, 3)
    h = np.asarray(half_widths, dtype=np.float64) * (1.0 + WIDTH_SLACK)
    worst = 0.0
    for s2, s3 in ((1, 1), (1, -1), (-1, 1), (-1, -1)):  # corners up to a common sign
        v = _W @ (np.array([1.0, s2, s3])[:, None] * h[:, None] * legs)  # (2001, 3)
        worst = max(worst, float(np.sqrt((v * v).sum(axis=1)).max()))
    slope = float((h * _W_SLOPE * np.linalg.norm(legs, axis=1)).sum())
    return (worst + slope * 0.5 / (len(_T) - 1)) * (1.0 + 1e-12)


def _second_derivative_bound(cp: np.ndarray, low: np.ndarray, high: np.ndarray) -> float:
    """A bound of max ||r''(t; λ)|| over t ∈ [0, 1] and λ in the box [low, high]."""
    # r(t; λ) is a quartic in t, affine in λ: its power coefficients at λ = 0 and the
    # derivatives along each λ_k, from the exact values at five parameters.
    t = np.linspace(0.0, 1.0, 5)
    vand = np.vander(t, 5, increasing=True)

    def coeffs(shape):
        b = basis(t, np.asarray(shape, dtype=np.float64))  # (5, 4)
        return np.linalg.solve(vand, b @ cp)  # (5, 3) power coefficients

    base = coeffs((0.0, 0.0, 0.0))
    dirs = [coeffs(e) - base for e in np.eye(3)]
    second = np.array([[0.0, 0.0, 2.0, 6.0, 12.0]]).T  # d²/dt² of t^j, coefficient of t^(j-2)
    c = (low + high) / 2
    h = (high - low) / 2
    mid = base + sum(ck * d for ck, d in zip(c, dirs, strict=True))
    # ||r''|| ≤ Σ_j |a_j| j(j−1) over t ∈ [0, 1]; each |a_j| ≤ |a_j(c)| + Σ_k h_k |∂a_j/∂λ_k|.
    amp = np.linalg.norm(mid, axis=1) + sum(
        hk * np.linalg.norm(d, axis=1) for hk, d in zip(h, dirs, strict=True)
    )
    return float((second[:, 0] * amp).sum()) * 1.01


def _work_fits(cp: np.ndarray, low: np.ndarray, high: np.ndarray, gap: float) -> bool:
    """Whether the per-curve check always resolves a curve clear by ``gap`` within its caps."""
    m = _second_derivative_bound(cp, low, high)
    if m == 0.0:
        return True
    w = np.sqrt(4.0 * gap / m)
    depth = int(np.ceil(np.log2(0.25 / w))) if w < 0.25 else 0
    return 4.0 / w < MAX_PIECES and depth < MAX_DEPTH


def certified_gap(size: float, margin: float, tool_radius: float, offset: float) -> float:
    """G: ``GAP × size``, raised to :data:`ULPS` ulps of margin + ρ + D + size.

    Every comparison of a cell's check (v ≥ margin + D + 2G, v + G < margin − D − G) and
    the values margin ± G then differ from the margin by far more than their rounding, so
    margin − G < margin and margin + G > margin hold in floating point as in the reals.

    >>> certified_gap(10.0, 0.5, 0.0, 1.0) == GAP * 10.0  # the polygon's scale decides
    True
    >>> g = certified_gap(10.0, 1e15, 0.0, 1.0)  # half an ulp of 1e15 is 0.0625
    >>> g, 1e15 - g < 1e15
    (2.0, True)
    """
    scale = abs(margin) + abs(tool_radius) + abs(offset) + abs(size)
    return max(GAP * size, ULPS * float(np.spacing(scale)))


@dataclass(frozen=True)
class ClearCells:
    """The certified cells of one polygon's λ box at the finest resolution.

    Attributes:
        low, high: (3,) the box.
        verdict: (n, n, n) int8 per finest cell: CLEAR, BLOCKED or UNDECIDED.
        clear_value: margin + G, a certified lower bound of the clearance of every curve in
            a CLEAR cell (scene units).
        blocked_value: margin − G, a certified upper bound for every curve in a BLOCKED cell.
        checks: clearance checks spent building the cells.
    """

    low: np.ndarray
    high: np.ndarray
    verdict: np.ndarray
    clear_value: float
    blocked_value: float
    checks: int

    @classmethod
    def build(
        cls,
        control_points,
        scene,
        tool_radius: float,
        margin: float,
        low,
        high,
        curves: int,
        cancel=None,
    ) -> ClearCells | None:
        """The cells for ``curves`` curves drawn in the box, or None when not worth it.

        Args:
            control_points: (4, 3) the polygon.
            scene: an :class:`opah.scene.Scene`.
            tool_radius, margin: as for :func:`opah.batch_clearance` (scene units).
            low, high: (3,) the λ box.
            curves: how many curves the sweep draws in the box (both sides of each pair).
        """
        cp = np.asarray(control_points, dtype=np.float64)
        low = np.asarray(low, dtype=np.float64)
        high = np.asarray(high, dtype=np.float64)
        finest = _finest(curves)
        if finest < 4 or len(scene) == 0:
            return None
        size = float(max(np.linalg.norm(a - b) for a in cp for b in cp))
        # D is largest on the coarsest grid; G is fixed for the build (clear/blocked values).
        d_max = offset_bound(cp, (high - low) / (2 * min(COARSE, finest)))
        gap = certified_gap(size, margin, tool_radius, d_max)
        clear_ok = _work_fits(cp, low, high, gap)
        verdict = np.zeros((finest,) * 3, np.int8)
        n = min(COARSE, finest)
        cells = np.stack(np.meshgrid(*[np.arange(n)] * 3, indexing="ij"), -1).reshape(-1, 3)
        checks = 0
        while len(cells):
            width = (high - low) / n
            centres = low + (cells + 0.5) * width
            d = offset_bound(cp, width / 2)
            # One margin check at margin + D + 2G: valid means the centre's clearance is at
            # least v ≥ that; invalid gives v with truth ≤ v + tolerance (1e-9 × size ≪ G).
            thr = margin + d + 2 * gap
            v = batch_clearance(cp, centres, scene, tool_radius, thr, domain="any", cancel=cancel)
            checks += len(cells)
            clear = (v >= thr) & clear_ok
            blocked = v + gap < margin - d - gap
            decided = clear | blocked
            level = np.zeros((n,) * 3, np.int8)
            at = tuple(cells[decided].T)
            level[at] = np.where(clear, CLEAR, BLOCKED)[decided]
            f = finest // n  # each cell of this level covers f³ finest cells
            up = level.repeat(f, 0).repeat(f, 1).repeat(f, 2)
            hit = up != UNDECIDED  # finest cells of this level's decided cells (disjoint)
            verdict[hit] = up[hit]
            rest = cells[~decided]
            if n == finest:
                break
            n *= 2
            kids = np.stack(np.meshgrid(*[np.arange(2)] * 3, indexing="ij"), -1).reshape(-1, 3)
            cells = (2 * rest[:, None, :] + kids[None, :, :]).reshape(-1, 3)
        return cls(low, high, verdict, margin + gap, margin - gap, checks)

    @property
    def resolution(self) -> int:
        return self.verdict.shape[0]

    def lookup(self, shapes: np.ndarray) -> np.ndarray:
        """(S,) int8: the verdict of each λ row of ``shapes`` (S, 3); UNDECIDED off the box."""
        sh = np.ascontiguousarray(shapes, dtype=np.float64)
        low, high = tuple(self.low.tolist()), tuple(self.high.tolist())
        return _core.cells_lookup(sh, low, high, self.verdict, UNDECIDED)

    def values(self, verdict: np.ndarray) -> np.ndarray:
        """(S,) the certified bound of each decided row (clear_value or blocked_value)."""
        return np.where(verdict == CLEAR, self.clear_value, self.blocked_value)
