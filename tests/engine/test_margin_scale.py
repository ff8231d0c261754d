"""Margins and tool radii at every magnitude: no false "clear" once the margin dwarfs the
polygon (its ulp above the cells' gap), and a one-line error beyond the coordinate limit."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import opah
from opah.engine import cells as C
from opah.engine.cells import BLOCKED, CLEAR, UNDECIDED, ClearCells, certified_gap
from opah.paper.examples import paper
from opah.scene import Scene, Sphere

HUGE = (1e100, 1e308)


def _box(sc):
    return np.asarray(sc.shape_box.low, float), np.asarray(sc.shape_box.high, float)


@pytest.mark.parametrize("margin", [1e12, 9.99999989e14, 1e15, 1e40])
def test_a_sweep_at_a_huge_margin_finds_no_valid_curve(margin, monkeypatch):
    # Example 1's obstacles lie within 40 units of every curve: nothing clears 1e12. The
    # cells used to call blocked cells clear once margin − G rounded to the margin.
    sc = paper(1, samples=2000, margin=margin)
    with_cells = opah.sweep(sc)
    assert with_cells.counts.valid_curves.sum() == 0
    monkeypatch.setattr(C, "ENABLED", False)
    assert opah.sweep(sc).counts.valid_curves.sum() == 0


def test_the_gap_exceeds_the_margins_rounding():
    for margin in (0.0, 0.5, 1e6, 1e12, 1e15, 1e30, 1e50):
        g = certified_gap(20.0, margin, 0.3, 2.0)
        assert g >= 1e-6 * 20.0
        # Both sides of the margin stay distinct from it, with room for D and ρ's rounding.
        assert margin - g < margin < margin + g
        assert (margin + 2.0 + 2 * g) - 2.0 - g > margin


@pytest.mark.parametrize("offset", [1e6, 1e15])
def test_cells_far_from_a_sphere_match_the_per_curve_check(offset):
    # A sphere `offset` away: the clearance of every curve is offset − (a few tens), so
    # margins just below and above that band decide the cells both ways at 1e15, where the
    # polygon's G (2e-5) is far below half an ulp of the margin (0.0625).
    sc = paper(1)
    low, high = _box(sc)
    cp = sc.polygons()[0]
    centre = cp.mean(axis=0) + np.array([offset, 0.0, 0.0])
    scene = Scene([Sphere(centre, 1.0)])
    lam = low + np.random.default_rng(1).uniform(size=(3000, 3)) * (high - low)
    exact = opah.batch_clearance(cp, lam, scene, domain="any")
    lo, hi = float(exact.min()), float(exact.max())
    for margin, want in ((lo - 20.0, CLEAR), (hi + 20.0, BLOCKED), ((lo + hi) / 2, None)):
        cells = ClearCells.build(cp, scene, 0.0, margin, low, high, curves=20000)
        verdict = cells.lookup(lam)
        decided = verdict != UNDECIDED
        per_curve = opah.check_obstacles(cp, lam, scene, margin, domain="any")
        assert np.array_equal(per_curve[decided], verdict[decided] == CLEAR)
        bound = cells.values(verdict)
        assert np.all(exact[verdict == CLEAR] >= bound[verdict == CLEAR])
        assert np.all(bound[verdict == CLEAR] >= margin)
        assert np.all(exact[verdict == BLOCKED] <= bound[verdict == BLOCKED])
        assert np.all(bound[verdict == BLOCKED] < margin)
        if want is not None:
            assert decided.mean() > 0.9 and set(verdict[decided].tolist()) == {want}


def test_a_plan_at_margin_1e15_is_infeasible():
    r = opah.plan(paper(1, samples=500, margin=1e15))
    assert r.status == "infeasible" and r.best is None


@pytest.mark.parametrize("value", HUGE)
@pytest.mark.parametrize("field", ["margin", "tool_radius"])
def test_margins_and_radii_beyond_the_coordinate_limit_are_refused(field, value):
    shown = repr(value).replace("e+", "e")
    msg = f"{field}: {shown} exceeds 1e50 in magnitude: distances would overflow float64"
    with pytest.raises(opah.errors.ScenarioError, match=msg):
        paper(1, samples=100, **{field: value})
    sc = paper(1, samples=100)
    cp = sc.polygons()[0]
    with pytest.raises(opah.OpahError, match=f"{field} = {shown} exceeds 1e50"):
        opah.batch_clearance(cp, np.zeros((1, 3)), sc.obstacles, **{field: value})
    # The limit itself is accepted (a radius of 1e50 blocks everything).
    assert paper(1, samples=100, **{field: 1e50}).margin >= 0


def test_the_core_refuses_a_huge_margin_with_the_same_words():
    from opah import _core

    sc = paper(1)
    cp = sc.polygons()[0]
    with pytest.raises(opah.OpahError) as err:
        _core.batch_clearance(cp, np.zeros((1, 3)), sc.obstacles.core, "any", 0.0, 1e100)
    assert str(err.value).startswith("margin = 1e100 exceeds 1e50 in magnitude")
    # And the limit is the core's coordinate limit.
    from opah._validate import MAX_COORDINATE

    _core.batch_clearance(cp, np.zeros((1, 3)), sc.obstacles.core, "any", MAX_COORDINATE)
    with pytest.raises(opah.OpahError, match="exceeds 1e50"):
        _core.batch_clearance(cp, np.zeros((1, 3)), sc.obstacles.core, "any", MAX_COORDINATE * 1.01)


@pytest.mark.parametrize("value", HUGE)
def test_a_sweep_at_a_huge_margin_is_refused(value):
    with pytest.raises(opah.OpahError, match=r"margin: .* exceeds 1e50"):
        opah.sweep({**paper(1, samples=100).to_dict(), "margin": value})


@pytest.mark.parametrize("margin", ["1e15", "1e100", "1e308"])
def test_the_cli_never_reports_clear_at_a_huge_margin(margin, tmp_path):
    path = tmp_path / "s.json"
    paper(1, samples=300).to_file(path)
    text = path.read_text()
    path.write_text(text.replace('"margin": 0.5', f'"margin": {margin}'))
    assert f'"margin": {margin}' in path.read_text()
    run = subprocess.run(
        [sys.executable, "-m", "opah", "plan", str(path), "--out", str(tmp_path / "o")],
        capture_output=True,
        text=True,
    )
    if margin == "1e15":
        assert run.returncode != 0 or "infeasible" in run.stdout + run.stderr
        assert "status: ok" not in run.stdout
    else:
        assert run.returncode == 1
        lines = run.stderr.strip().splitlines()
        assert len(lines) == 1 and "margin" in lines[0] and "exceeds 1e50" in lines[0], lines
        assert str(path) in lines[0]


def test_start_and_goal_far_from_the_origin_name_the_right_reason():
    sc = paper(1, samples=100)
    d = sc.to_dict()
    shift = np.array([1e15, 0.0, 0.0])
    with pytest.raises(opah.errors.ScenarioError) as err:
        opah.Scenario.from_dict(
            {**d, "start": (sc.start + shift).tolist(), "goal": (sc.goal + shift).tolist()}
        )
    assert "coincide" not in str(err.value) and "cannot resolve" in str(err.value)
    with pytest.raises(opah.errors.ScenarioError, match="coincide"):
        opah.Scenario.from_dict({**d, "goal": d["start"]})
