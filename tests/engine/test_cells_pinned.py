"""The certified λ-cells pinned exactly: closed-form values of the offset bound, the curvature
bound from an independent polynomial fit, the work-cap threshold, the gap's ulps, and a replay
of every check a build makes against the rule its docstring states.

Each test here kills mutants of engine/cells.py that the sampling tests of test_cells.py let
through (docs/mutation.md lists them)."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.polynomial import polynomial as npoly
from scipy.spatial.distance import pdist

import opah
from opah.engine import cells as C
from opah.engine.cells import BLOCKED, CLEAR, UNDECIDED, ClearCells, certified_gap, offset_bound
from opah.paper.examples import paper
from opah.scene import Scene, Sphere

GRID = 2000  # offset_bound's t grid has GRID + 1 points
SLACK = (1.0 + C.WIDTH_SLACK) * (1.0 + 1e-12)  # its two documented inflations


def _box(sc):
    return np.asarray(sc.shape_box.low, float), np.asarray(sc.shape_box.high, float)


@pytest.mark.parametrize(
    "k,sup,slope",
    [
        # w_1 = s³t peaks at t = 1/4 (27/256), |w_1'| ≤ 1; w_2 = 3/2 s²t² at t = 1/2 (3/32),
        # |w_2'| ≤ √3/6; w_3 = s t³ at t = 3/4 (27/256), |w_3'| ≤ 1. Each peak is a grid
        # point, so the grid maximum is the sup exactly.
        (0, 27 / 256, 1.0),
        (1, 3 / 32, np.sqrt(3) / 6),
        (2, 27 / 256, 1.0),
    ],
)
def test_offset_bound_is_the_closed_form_sup_plus_its_allowance(k, sup, slope):
    # Legs of lengths 2, 3, 5: the offset along λ_k is h_k w_k(t) (P_k − P_{k−1}).
    p = np.array([[0.0, 0, 0], [2, 0, 0], [2, 3, 0], [2, 3, 5]])
    leg = [2.0, 3.0, 5.0][k]
    h = np.zeros(3)
    h[k] = 0.7
    want = (0.7 * leg * sup + 0.7 * slope * leg * 0.5 / GRID) * SLACK
    assert offset_bound(p, h) == pytest.approx(want, rel=1e-13, abs=0.0)


def test_offset_bound_takes_the_corner_where_every_leg_adds_up():
    # Legs e, −e, −e: the offset at λ − c = h(1, −1, −1) is h (w_1 + w_2 + w_3)(t) e, the
    # only corner (up to the common sign) where the three terms add. Dense sampling of
    # opah.Curve at that corner is the independent sup.
    e = np.array([0.0, 0.0, 1.0])
    p = np.array([0 * e, e, 0 * e, -e])
    c, h = np.zeros(3), np.full(3, 0.4)
    t = np.linspace(0.0, 1.0, 100_001)
    base = opah.Curve(p, tuple(c), domain="any").evaluate(t)
    corner = opah.Curve(p, tuple(c + h * np.array([1, -1, -1])), domain="any").evaluate(t)
    sup = float(np.linalg.norm(corner - base, axis=1).max())
    d = offset_bound(p, h)
    assert sup <= d <= sup * 1.01


def _power_coefficients(cp, lam, t):
    """(5, 3) power-basis coefficients of r(t; λ), fitted to opah.Curve's points (numpy)."""
    pts = opah.Curve(cp, tuple(lam), domain="any").evaluate(t)
    return np.stack([npoly.polyfit(t, pts[:, i], 4) for i in range(3)], axis=1)


def test_the_second_derivative_bound_is_its_formula_on_an_independent_fit():
    # Σ_j j(j−1) (|a_j(c)| + Σ_k h_k |∂a_j/∂λ_k|) × 1.01, with the a_j fitted by numpy to
    # points of opah.Curve (the quartic is exact, so the fit is to rounding).
    rng = np.random.default_rng(4)
    t = np.linspace(0.0, 1.0, 41)
    for _ in range(4):
        cp = rng.normal(size=(4, 3)) * rng.uniform(0.5, 5)
        lo = rng.uniform(-1, 0.5, 3)
        hi = lo + rng.uniform(0.2, 1.5, 3)
        c, h = (lo + hi) / 2, (hi - lo) / 2
        at_c = _power_coefficients(cp, c, t)
        amp = np.linalg.norm(at_c, axis=1)
        for k in range(3):
            step = np.zeros(3)
            step[k] = 1.0
            slope = _power_coefficients(cp, c + step, t) - at_c  # affine in λ: exact
            amp += h[k] * np.linalg.norm(slope, axis=1)
        want = float(np.dot([0, 0, 2, 6, 12], amp)) * 1.01
        assert C._second_derivative_bound(cp, lo, hi) == pytest.approx(want, rel=1e-9)


def test_the_work_cap_guard_switches_at_the_piece_cap():
    # A curve clear by the gap G needs pieces no narrower than w = √(4G / m) (m the bound of
    # ||r''||), so fewer than 4 / w pieces: the guard holds iff 4 / w < MAX_PIECES, i.e.
    # G > m (4 / MAX_PIECES)² / 4. The depth cap (52 halvings) never binds first.
    sc = paper(1)
    low, high = _box(sc)
    for k in (0, 3, 9):
        cp = sc.polygons()[k]
        m = C._second_derivative_bound(cp, low, high)
        edge = m * (4.0 / C.MAX_PIECES) ** 2 / 4.0
        assert C._work_fits(cp, low, high, edge * 1.001)
        assert not C._work_fits(cp, low, high, edge * 0.999)


@pytest.mark.parametrize("which", ["margin", "tool_radius", "offset"])
def test_the_gap_is_sixteen_ulps_of_whichever_term_dominates(which):
    values = {"margin": 0.5, "tool_radius": 0.1, "offset": 1.0, which: 1e15}
    g = certified_gap(10.0, values["margin"], values["tool_radius"], values["offset"])
    scale = 10.0 + values["margin"] + values["tool_radius"] + values["offset"]
    assert g == C.ULPS * np.spacing(scale) == 2.0  # ulp(1e15) = 0.125
    assert certified_gap(1e6, 0.5, 0.1, 1.0) == C.GAP * 1e6  # the polygon's scale decides
    # The size counts too: 2⁴⁰ − 5 + 10 lies in the binade of 2⁴⁰ (ulp 2⁻¹²), 2⁴⁰ − 5 does not.
    assert certified_gap(10.0, 2.0**40 - 5.0, 0.0, 0.0) == C.ULPS * 2.0 ** (40 - 52)


def _far_scene(cp, distance):
    return Scene([Sphere(cp.mean(axis=0) + np.array([distance, 0.0, 0.0]), 1.0)])


@pytest.mark.parametrize("curves,finest", [(255, None), (256, 4), (16383, 8), (16384, 16)])
def test_the_finest_resolution_follows_the_curve_count(curves, finest):
    # Finest n: the largest power of 2 (≤ 64) with 4 n³ ≤ curves; below n = 4, no cells.
    sc = paper(1)
    low, high = _box(sc)
    cp = sc.polygons()[0]
    cells = ClearCells.build(cp, _far_scene(cp, 1e3), 0.0, 0.5, low, high, curves)
    assert (cells is None) if finest is None else (cells.resolution == finest)


def test_the_resolution_stops_at_the_finest_cap():
    sc = paper(1)
    low, high = _box(sc)
    cp = sc.polygons()[0]
    cells = ClearCells.build(cp, _far_scene(cp, 1e3), 0.0, 0.5, low, high, 10**9)
    assert cells.resolution == C.FINEST == 64
    assert np.all(cells.verdict == CLEAR)  # the first grid decides every cell


def test_a_cancelled_token_stops_the_build():
    sc = paper(1)
    low, high = _box(sc)
    token = opah.CancelToken()
    token.cancel()
    with pytest.raises(opah.errors.Cancelled):
        ClearCells.build(
            sc.polygons()[0], sc.obstacles, sc.tool_radius, sc.margin, low, high, 20000, token
        )


def _replay(monkeypatch, cp, scene, rho, margin, low, high, curves):
    """Build the cells while recording every check, then replay the documented rule."""
    calls = []
    real = C.batch_clearance

    def recording(cp_, centres, scene_, rho_, thr, **kw):
        v = real(cp_, centres, scene_, rho_, thr, **kw)
        calls.append((np.array(centres), thr, kw, np.array(v)))
        return v

    monkeypatch.setattr(C, "batch_clearance", recording)
    cells = ClearCells.build(cp, scene, rho, margin, low, high, curves)
    monkeypatch.undo()
    finest = cells.resolution
    size = float(pdist(cp).max())  # the polygon's diameter, by scipy
    coarse = min(C.COARSE, finest)
    gap = certified_gap(size, margin, rho, offset_bound(cp, (high - low) / (2 * coarse)))
    assert cells.clear_value == margin + gap and cells.blocked_value == margin - gap
    fits = C._work_fits(cp, low, high, gap)
    want = np.full((finest,) * 3, UNDECIDED, np.int8)
    todo = {tuple(i) for i in np.ndindex(coarse, coarse, coarse)}  # cells of this level
    n = coarse
    for centres, thr, kw, v in calls:
        assert kw == {"domain": "any", "cancel": None}
        width = (high - low) / n
        idx = np.rint((centres - low) / width - 0.5).astype(int)
        assert np.allclose(low + (idx + 0.5) * width, centres, rtol=0, atol=1e-12)
        assert {tuple(i) for i in idx} == todo and len(idx) == len(todo)  # each once
        d = offset_bound(cp, width / 2)
        assert thr == margin + d + 2 * gap
        f = finest // n
        rest = set()
        for i, vi in zip(idx, v, strict=True):
            region = tuple(slice(a * f, (a + 1) * f) for a in i)
            if vi >= thr and fits:
                want[region] = CLEAR
            elif vi + gap < margin - d - gap:
                want[region] = BLOCKED
            else:
                rest.add(tuple(i))
        todo = {tuple(2 * np.array(i) + np.array(k)) for i in rest for k in np.ndindex(2, 2, 2)}
        n *= 2
    assert n // 2 == finest or not todo  # the last level checked was the finest (or done)
    assert np.array_equal(cells.verdict, want)
    assert cells.checks == sum(len(c[0]) for c in calls)
    return cells


def test_every_check_of_a_build_follows_the_rule(monkeypatch):
    # Example 2's polygons: both CLEAR and BLOCKED cells, on several levels.
    sc = paper(2)
    low, high = _box(sc)
    seen = set()
    for k in (0, 1):
        cells = _replay(
            monkeypatch,
            sc.polygons()[k],
            sc.obstacles,
            sc.tool_radius,
            sc.margin,
            low,
            high,
            20000,
        )
        seen |= set(np.unique(cells.verdict).tolist())
    assert {CLEAR, BLOCKED, UNDECIDED} <= seen


def test_every_check_follows_the_rule_with_a_tool_radius_and_solids(monkeypatch):
    from opah.scene import Box, Capsule

    sc = paper(1)
    low, high = _box(sc)
    cp = sc.polygons()[0]
    rng = np.random.default_rng(0)
    lo, hi = cp.min(axis=0) - 3, cp.max(axis=0) + 3
    scene = Scene(
        [Sphere(rng.uniform(lo, hi), 0.5) for _ in range(2)]
        + [Box(rng.uniform(lo, hi), [0.3, 0.6, 0.4], rng.normal(size=4))]
        + [Capsule(rng.uniform(lo, hi), rng.uniform(lo, hi), 0.2)]
    )
    _replay(monkeypatch, cp, scene, 0.2, 0.3, low, high, 20000)


def test_lookup_reads_integer_rows_as_numbers():
    sc = paper(1)
    low, high = _box(sc)
    cp = sc.polygons()[0]
    cells = ClearCells.build(cp, _far_scene(cp, 1e3), 0.0, 0.5, low, high, 20000)
    corner = [[int(np.ceil(x)) for x in low]]  # an integer λ row inside the box, if any
    inside = np.all((np.array(corner) >= low) & (np.array(corner) <= high))
    want = CLEAR if inside else UNDECIDED
    assert cells.lookup(corner).tolist() == [want]
    assert cells.lookup(np.array(corner, dtype=np.int64)).tolist() == [want]


def test_the_gap_counts_the_coarse_cells_offset_in_its_ulps(monkeypatch):
    # A margin just below 2⁴⁰ such that margin + size + D crosses into the next binade only
    # with the full D of a coarse cell: a D that were too small (or left out) would halve G.
    sc = paper(1)
    low, high = _box(sc)
    cp = sc.polygons()[0]
    size = float(pdist(cp).max())
    d = offset_bound(cp, (high - low) / (2 * C.COARSE))
    margin = 2.0**40 - size - 0.9 * d
    assert margin + size + 0.6 * d < 2.0**40 <= margin + size + d
    cells = _replay(monkeypatch, cp, _far_scene(cp, 1e3), 0.0, margin, low, high, 20000)
    assert cells.clear_value - margin == pytest.approx(C.ULPS * 2.0 ** (40 - 52), rel=1e-3)
    assert np.all(cells.verdict == BLOCKED)  # nothing clears 2⁴⁰ here
