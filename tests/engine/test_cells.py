"""Certified λ-cells (opah.engine.cells): the offset bound, the verdicts against the
per-curve check and the exact clearance, and sweeps that are the same with and without."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import opah
from opah.engine import cells as C
from opah.engine.cells import BLOCKED, CLEAR, UNDECIDED, ClearCells, offset_bound
from opah.paper.examples import paper

ROOT = Path(__file__).resolve().parents[2]


def _box(sc):
    return np.asarray(sc.shape_box.low, float), np.asarray(sc.shape_box.high, float)


def test_offset_bound_is_the_sup_over_the_box():
    # Independent: evaluate the curves at the box's corners (the sup of a sum of |λ_k − c_k|
    # terms is at a corner) on a dense t grid with opah.Curve.
    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 1.0, 20001)
    for case in range(8):
        p = rng.normal(size=(4, 3)) * rng.uniform(0.1, 10)
        if case % 2:  # collinear legs
            p = np.cumsum(np.outer(rng.uniform(0.5, 2, 4), rng.normal(size=3)), axis=0)
        c = rng.uniform(-1, 1, 3)
        h = rng.uniform(0.0, 0.5, 3)
        base = opah.Curve(p, tuple(c), domain="any").evaluate(t)
        worst = 0.0
        for signs in np.ndindex(2, 2, 2):
            lam = c + h * (2 * np.array(signs) - 1)
            r = opah.Curve(p, tuple(lam), domain="any").evaluate(t)
            worst = max(worst, float(np.linalg.norm(r - base, axis=1).max()))
        d = offset_bound(p, h)
        assert worst <= d
        assert d <= worst * (1 + 1e-2)  # tight: its grid allowance L Δt / 2 is < 1 % here
        # And inside the box it still holds.
        for lam in c + h * rng.uniform(-1, 1, (20, 3)):
            r = opah.Curve(p, tuple(lam), domain="any").evaluate(t)
            assert np.linalg.norm(r - base, axis=1).max() <= d


@pytest.mark.parametrize("example,polygons", [(1, [0, 7, 9]), (2, [0, 1])])
def test_cell_verdicts_are_the_per_curve_verdicts(example, polygons):
    sc = paper(example)
    low, high = _box(sc)
    rng = np.random.default_rng(example)
    decided_total = 0
    seen = set()
    for k in polygons:
        cp = sc.polygons()[k]
        cells = ClearCells.build(
            cp, sc.obstacles, sc.tool_radius, sc.margin, low, high, curves=20000
        )
        assert cells is not None and cells.resolution == 16
        lam = low + rng.uniform(size=(4000, 3)) * (high - low)
        verdict = cells.lookup(lam)
        bound = np.where(verdict == UNDECIDED, np.nan, cells.values(verdict))
        per_curve = opah.check_obstacles(
            cp, lam, sc.obstacles, sc.margin, sc.tool_radius, domain="any"
        )
        decided = verdict != UNDECIDED
        decided_total += decided.sum()
        seen |= set(verdict[decided].tolist())
        assert np.array_equal(per_curve[decided], verdict[decided] == CLEAR)
        exact = opah.batch_clearance(cp, lam[decided], sc.obstacles, sc.tool_radius, domain="any")
        # CLEAR: a certified lower bound ≥ margin; BLOCKED: an upper bound < margin.
        v, b = verdict[decided], bound[decided]
        assert np.all(b[v == CLEAR] >= sc.margin) and np.all(exact[v == CLEAR] >= b[v == CLEAR])
        assert np.all(b[v == BLOCKED] < sc.margin)
        assert np.all(exact[v == BLOCKED] <= b[v == BLOCKED])
        assert np.all(np.isnan(bound[~decided]))
    # The cells do decide most curves on these polygons (else this test checks nothing).
    assert decided_total > 0.5 * 4000 * len(polygons)
    assert CLEAR in seen and (example != 2 or BLOCKED in seen)


def test_cell_verdicts_on_solid_obstacles_with_a_tool_radius():
    # Spheres, a rotated box, a capsule and a cloud around Example 1's polygon 0, ball tool.
    from opah.scene import Box, Capsule, PointCloud, Scene, Sphere

    sc = paper(1)
    low, high = _box(sc)
    cp = sc.polygons()[0]
    rng = np.random.default_rng(0)  # a scene that both clears and blocks whole cells
    lo, hi = cp.min(axis=0) - 3, cp.max(axis=0) + 3
    scene = Scene(
        [Sphere(rng.uniform(lo, hi), 0.5) for _ in range(2)]
        + [Box(rng.uniform(lo, hi), [0.3, 0.6, 0.4], rng.normal(size=4))]
        + [Capsule(rng.uniform(lo, hi), rng.uniform(lo, hi), 0.2)]
        + [PointCloud(rng.uniform(lo, hi, (30, 3)))]
    )
    rho, margin = 0.2, 0.3
    cells = ClearCells.build(cp, scene, rho, margin, low, high, curves=20000)
    lam = low + rng.uniform(size=(3000, 3)) * (high - low)
    verdict = cells.lookup(lam)
    bound = cells.values(verdict)
    decided = verdict != UNDECIDED
    per_curve = opah.check_obstacles(cp, lam, scene, margin, rho, domain="any")
    assert np.array_equal(per_curve[decided], verdict[decided] == CLEAR)
    exact = opah.batch_clearance(cp, lam, scene, rho, domain="any")
    assert np.all(exact[verdict == CLEAR] >= bound[verdict == CLEAR])
    assert np.all(exact[verdict == BLOCKED] <= bound[verdict == BLOCKED])
    assert 0.3 < decided.mean() and np.any(verdict == CLEAR) and np.any(verdict == BLOCKED)


def test_rows_outside_the_box_and_small_sweeps_are_left_to_the_per_curve_check():
    sc = paper(1)
    low, high = _box(sc)
    cp = sc.polygons()[3]
    assert ClearCells.build(cp, sc.obstacles, sc.tool_radius, sc.margin, low, high, 200) is None
    cells = ClearCells.build(cp, sc.obstacles, sc.tool_radius, sc.margin, low, high, 5000)
    outside = np.array([low - 0.1, high + 1e-9, [low[0], high[1], high[2] + 1]])
    verdict = cells.lookup(outside)
    assert np.all(verdict == UNDECIDED)
    corners = np.array([low, high])
    verdict = cells.lookup(corners)  # the box is closed
    assert np.all(verdict == cells.verdict[(0, -1), (0, -1), (0, -1)])
    empty = opah.scene.Scene([])
    assert ClearCells.build(cp, empty, 0.0, 0.5, low, high, 10**6) is None


def test_the_work_cap_guard_turns_clear_cells_off():
    # A polygon so curved for its size that a curve clear by the gap could need more pieces
    # than the per-curve check allows: no cell is CLEAR (BLOCKED ones are still sound).
    sc = paper(1)
    low, high = _box(sc)
    cp = sc.polygons()[3]
    size = max(np.linalg.norm(a - b) for a in cp for b in cp)
    assert C._work_fits(cp, low, high, C.GAP * size)
    assert not C._work_fits(cp, low, high, 1e-9 * C.GAP * size)


def test_the_caps_are_the_cores():
    src = (ROOT / "rust/core/src/scene/clearance.rs").read_text()
    assert re.search(r"pub const MAX_PIECES: usize = 1 << (\d+);", src).group(1) == str(
        C.MAX_PIECES.bit_length() - 1
    )
    assert re.search(r"const MAX_DEPTH: u32 = (\d+);", src).group(1) == str(C.MAX_DEPTH)


@pytest.mark.parametrize("seed", [0, 5])
def test_a_plan_is_the_same_with_and_without_cells(seed, monkeypatch):
    sc = paper(1, samples=3000)
    with_cells = opah.plan(sc, seed=seed, threads=2)
    monkeypatch.setattr(C, "ENABLED", False)
    without = opah.plan(sc, seed=seed, threads=2)
    assert with_cells.status == without.status
    assert np.array_equal(with_cells.counts["valid_pairs"], without.counts["valid_pairs"])
    assert np.array_equal(with_cells.counts["valid_curves"], without.counts["valid_curves"])
    assert with_cells.candidates.csv() == without.candidates.csv()
    assert len(with_cells.candidates.csv().splitlines()) > 10


def test_a_process_keeps_the_cells_of_a_few_polygons_and_rebuilds_the_same():
    from opah.engine.spec import CELL_CACHE, SweepSpec
    from opah.engine.stream import Stream

    sc = paper(1, samples=2000)
    spec = SweepSpec(sc, Stream(np.random.SeedSequence(0), 2000, sc.shape_box))
    first = spec.cells(0)
    for k in range(1, 6):
        spec.cells(k)
    assert len(spec.__dict__["_cells"]) == CELL_CACHE
    again = spec.cells(0)  # evicted, rebuilt
    assert again is not first
    assert np.array_equal(again.verdict, first.verdict)
    assert again.clear_value == first.clear_value


def test_the_second_derivative_bound_holds_over_the_box():
    # Independent: ||r''(t; λ)|| from opah.Curve on a t grid, at the box's corners and at
    # random λ inside. The bound only guards the work cap, so it may be loose, not low.
    rng = np.random.default_rng(11)
    t = np.linspace(0.0, 1.0, 401)
    for _ in range(6):
        cp = rng.normal(size=(4, 3)) * rng.uniform(0.1, 10)
        lo = rng.uniform(-2, 0, 3)
        hi = lo + rng.uniform(0.1, 2, 3)
        bound = C._second_derivative_bound(cp, lo, hi)
        lams = [np.where(np.array(c) == 1, hi, lo) for c in np.ndindex(2, 2, 2)]
        lams += list(lo + rng.uniform(size=(50, 3)) * (hi - lo))
        worst = max(
            float(
                np.linalg.norm(
                    opah.Curve(cp, tuple(lam), domain="any").derivative(t, 2), axis=1
                ).max()
            )
            for lam in lams
        )
        assert worst <= bound <= 20 * worst
