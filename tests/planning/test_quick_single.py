"""The quick single cubic (a short time budget's fit): certified, as short as OMPL's simplified
route where the full fit is, and a fraction of the full fit's evaluations; the route stage
fits it before the blends in a short budget."""

from __future__ import annotations

import numpy as np
import pytest

import opah
from box_distance import box_distance
from opah.planning import route
from opah.planning.fit import Segment
from opah.planning.ompl_route import route_vertices
from opah.planning.route import DEFAULT_ROUTE_WORK, SHORT_BUDGET, _slack
from opah.planning.single_cubic import QUICK_ABANDON, QUICK_EVALUATIONS, single_segment

pytest.importorskip("ompl")


def dense_clearance(curve, scene, n: int = 8001) -> float:
    """The least distance of n points of the curve to the scene's axis-aligned boxes (numpy,
    closed form: the norm of the excess over the half extents)."""
    pts = curve.evaluate(np.linspace(0.0, 1.0, n))
    return box_distance(pts, scene)


def _default_route(name: str, seed: int):
    sc = opah.examples.scene(name)
    need = sc.margin + sc.tool_radius
    pts = route_vertices(
        sc.obstacles, sc.start, sc.goal, need, vertex_clearance=need + _slack(sc, need),
        time_budget=60.0, seed=seed, planner="bitstar", work=DEFAULT_ROUTE_WORK,
    )  # fmt: skip
    return sc, need, pts


@pytest.fixture
def count_certificates(monkeypatch):
    """How many certificates (the core's clearance of a segment) the fit evaluates."""
    calls = [0]
    bound = Segment.bound

    def counted(self, scene):
        calls[0] += 1
        return bound(self, scene)

    monkeypatch.setattr(Segment, "bound", counted)
    return calls


@pytest.mark.parametrize("seed", [0, 1, 3])
def test_the_quick_cubic_is_certified_and_short(seed, count_certificates):
    sc, need, pts = _default_route("shelf", seed)
    core = sc.obstacles.core
    full = single_segment(pts, core, need, shortest=True)
    spent_full = count_certificates[0]
    count_certificates[0] = 0
    quick = single_segment(pts, core, need, shortest=True, quick=True)
    spent_quick = count_certificates[0]
    assert full is not None and quick is not None
    # Certified by the core, and by 8001 points against the boxes' closed-form distances.
    curve = quick.curve()
    assert opah.clearance(curve, sc.obstacles).lower_bound >= need
    assert dense_clearance(curve, sc.obstacles) >= need
    # At most the two phases' evaluations (+1: the kept curve's check), under a third of the
    # full fit's, and within 1 % of its length (measured: -0.4 to +0.9 % on these seeds).
    assert spent_quick <= sum(QUICK_EVALUATIONS) + 2 < spent_full / 3
    assert quick.length() <= 1.01 * full.length()
    # Shorter than the route it follows (the route keeps a slack more at its corners).
    assert quick.length() < np.linalg.norm(np.diff(pts, axis=0), axis=1).sum()


def test_a_route_without_a_single_cubic_is_given_up_early(count_certificates):
    # bug_trap's default route at seed 1 has 6 vertices around the trap: no certified cubic
    # from any of the three starts, full or quick.
    sc, need, pts = _default_route("bug_trap", 1)
    core = sc.obstacles.core
    assert single_segment(pts, core, need, shortest=True) is None
    spent_full = count_certificates[0]
    count_certificates[0] = 0
    assert single_segment(pts, core, need, shortest=True, quick=True) is None
    assert count_certificates[0] == 3 * QUICK_ABANDON < spent_full / 5


def test_a_short_budget_fits_the_quick_cubic_before_the_blends(monkeypatch):
    calls: list = []
    blends, single = route.route_segments, route.single_segment

    def spy_blends(*args, deadline=None):
        calls.append("blends")
        return blends(*args, deadline=deadline)

    def spy_single(*args, quick=False, **kw):
        calls.append(("single", quick))
        return single(*args, quick=quick, **kw)

    monkeypatch.setattr(route, "route_segments", spy_blends)
    monkeypatch.setattr(route, "single_segment", spy_single)
    sc = opah.examples.scene("wall_hole")
    budget = 0.2  # short (< SHORT_BUDGET); its search ends at 0.75 of it, the cubic's at 0.95
    assert budget < SHORT_BUDGET
    r = opah.plan(sc, seed=0, time_budget=budget)
    assert r.ok and r.settings["family"] == "route"
    assert calls[0] == ("single", True)
    assert all(c == ("single", True) for c in calls if c != "blends")
    for seg in r.path.segments:
        assert dense_clearance(seg, sc.obstacles) >= sc.margin + sc.tool_radius
    # Without a budget the full fit runs, after the blends.
    calls.clear()
    assert opah.plan(sc, seed=0).ok
    assert calls[:2] == ["blends", ("single", False)]


def test_the_fit_keeps_a_quarter_of_a_budget_up_to_a_second():
    # A short budget: SHORT_FIT_SHARE of it; from SHORT_BUDGET on: a quarter, at most 1 s.
    assert route._fit_reserve(0.05) == route.SHORT_FIT_SHARE * 0.05
    assert route._fit_reserve(
        np.nextafter(SHORT_BUDGET, 0)
    ) == route.SHORT_FIT_SHARE * np.nextafter(SHORT_BUDGET, 0)
    assert route._fit_reserve(SHORT_BUDGET) == 0.25 * SHORT_BUDGET
    assert route._fit_reserve(2.0) == 0.5
    assert route._fit_reserve(4.0) == 1.0
    assert route._fit_reserve(30.0) == 1.0
