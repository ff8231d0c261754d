"""``plan(..., time_budget=S)``: anytime, within 20 % + 50 ms, and the same bits when it fits.

A behaviour test, not a speed target: the plan must stop near its budget whatever the sweep
would cost (10⁶ pairs on the paper's ten polygons take about ten seconds), and a budget that every
block fits in must give the unbudgeted result bit for bit.

Small budgets (50 ms) are below what a loaded machine can promise for a single run: the work a
result cannot do without (the route stage's first RRT-Connect route, one pass of vertex
shortcuts and one blend per corner; the sweep's first block, the pilot of the certification
and its clustering) takes 20–40 ms on a quiet 2-core machine, 2–3× that under load. Those
runs are judged by their median over five seeds, and each stage's deadline is tested on its
own below with a deadline already past, which no load can make flaky.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import time

import numpy as np
import pytest

import opah
from opah.engine import BLOCK_SIZE
from opah.paper.examples import paper
from opah.planning.certify import PILOT, certify, certify_by
from opah.planning.fit import route_segments
from opah.planning.ompl_route import route_vertices
from opah.planning.rank import rank
from opah.planning.route import _slack
from opah.planning.route_search import anytime_route
from opah.planning.screen import screen


@pytest.fixture(scope="module")
def warm():
    # The first plan of a process imports the clustering back ends and spins up the core's
    # threads; the budget covers that too, but the test measures the planner, not imports.
    opah.plan(paper(1), samples=300)


@pytest.mark.parametrize("budget", [0.5, 1.5])
def test_the_budget_is_respected_and_what_ran_is_recorded(warm, budget):
    t0 = time.perf_counter()
    r = opah.plan(paper(1), samples=1_000_000, time_budget=budget)  # ~10 s unbudgeted
    wall = time.perf_counter() - t0
    assert wall <= 1.2 * budget + 0.05, wall
    tb = r.settings["time_budget"]
    assert tb["seconds"] == budget and tb["blocks_total"] == 10 * 123
    assert not tb["complete"] and tb["blocks"] == len(tb["done"]) < tb["blocks_total"]
    if r.ok:  # the best certified pair of the blocks that ran
        assert r.pair.best_clearance >= r.scenario.margin
        done = {tuple(kb) for kb in tb["done"]}
        rows = zip(r.candidates.polygon, r.candidates.sample // BLOCK_SIZE, strict=True)
        assert {(int(k), int(b)) for k, b in rows} <= done  # only blocks that ran
    else:
        assert "time budget" in r.reason


def test_a_budget_that_fits_gives_the_unbudgeted_bits(warm):
    r = opah.plan(paper(2), samples=2000, time_budget=60.0)
    r0 = opah.plan(paper(2), samples=2000)
    assert r.settings["time_budget"]["complete"]
    assert r.candidates == r0.candidates and r.best == r0.best
    np.testing.assert_array_equal(r.linkage, r0.linkage)
    assert "time_budget" not in r0.settings


@pytest.mark.parametrize("bad", [0, -1.0, float("nan"), float("inf"), "1", True])
def test_a_bad_budget_names_the_argument(bad):
    with pytest.raises(opah.OpahError, match="time_budget"):
        opah.plan(paper(1), samples=10, time_budget=bad)


def test_cli_time_budget(tmp_path):
    run = [sys.executable, "-m", "opah", "plan", "--samples", "100000", "--quiet"]
    r = subprocess.run([*run, "--time-budget", "0"], capture_output=True, text=True)
    assert r.returncode in (1, 2) and "--time-budget" in r.stderr and r.stdout == ""
    r = subprocess.run([*run, "--time-budget", "2"], capture_output=True, text=True, timeout=60)
    assert r.returncode in (0, 2), r.stderr  # ok, or infeasible within the budget (exit 2)
    assert "time budget 2 s:" in r.stdout


def _tolerance(budget: float) -> float:
    return 1.2 * budget + 0.05  # the "within 20 % plus 50 ms"


@pytest.fixture(scope="module")
def warm_route():
    # OMPL and NLopt are imported on a process's first route (about 0.1 s, outside any
    # budget a user would set for the planning itself).
    opah.plan(opah.examples.scene("wall_hole"), seed=0, time_budget=0.3)


def _rrt_connect_route(sc, seed: int, **options):
    """(margin + tool radius, slack, vertices) of one RRT-Connect route of ``sc``."""
    need = sc.margin + sc.tool_radius
    slack = _slack(sc, need)
    pts = route_vertices(
        sc.obstacles,
        sc.start,
        sc.goal,
        need,
        vertex_clearance=need + slack,
        time_budget=5.0,
        seed=seed,
        planner="rrtconnect",
        **options,
    )
    return need, slack, pts


def _floor(sc, seed: int) -> float:
    """Seconds the work a route result cannot do without takes on this machine now: the
    first RRT-Connect route, one pass of vertex shortcuts (a deadline already past) and the
    first clearing blend at each corner."""
    t0 = time.perf_counter()
    need, slack, pts = _rrt_connect_route(sc, seed, deadline=t0)
    route_segments(pts, sc.obstacles.core, need, slack, deadline=t0)
    return time.perf_counter() - t0


@pytest.mark.parametrize("budget", [0.05, 0.5])
@pytest.mark.parametrize("name", ["wall_hole", "random_spheres"])
def test_the_route_stage_keeps_small_budgets(warm_route, name, budget):
    sc = opah.examples.scene(name)
    walls, floors = [], []
    for seed in range(5 if budget < 0.1 else 2):
        floors.append(_floor(sc, seed))
        t0 = time.perf_counter()
        r = opah.plan(sc, seed=seed, time_budget=budget)
        walls.append(time.perf_counter() - t0)
        assert r.ok, r.reason
        # Certified whatever the clock did: every segment, and a dense look at the path.
        assert opah.clearance(r.path, sc.obstacles, sc.tool_radius).lower_bound >= sc.margin
    # Within 20 % + 50 ms of the budget, or of the least work a result needs if a loaded
    # machine makes that longer than the budget (10–20 ms on a quiet one).
    limit = _tolerance(max(budget, statistics.median(floors)))
    assert statistics.median(walls) <= limit, (walls, floors)


def test_the_sweep_keeps_a_small_budget(warm):
    walls = []
    for seed in range(5):
        t0 = time.perf_counter()
        r = opah.plan(paper(1), samples=1_000_000, seed=seed, time_budget=0.05)
        walls.append(time.perf_counter() - t0)
        if r.ok:
            assert r.pair.best_clearance >= r.scenario.margin
            n = r.settings["time_budget"]["certified"]
            assert PILOT <= n <= 1000 and len(r.candidates.polygon) == n
    assert statistics.median(walls) <= _tolerance(0.05), walls


def test_certify_past_its_deadline_certifies_the_pilot_rows_as_certify_does():
    sc = paper(1).replace(samples=2000)
    best = rank(screen(sc, keep=1000, sampling="uniform", seed=np.random.SeedSequence(0)).best)
    assert len(best) > PILOT
    full = certify(sc, best)
    n, clear, partner = certify_by(sc, best, None, time.perf_counter() - 1.0)
    assert n == PILOT
    np.testing.assert_array_equal(clear, full[0][:PILOT])
    np.testing.assert_array_equal(partner, full[1][:PILOT])
    n, clear, partner = certify_by(sc, best, None, time.perf_counter() + 60.0)
    assert n == len(best)  # time for every row: certify's result, bit for bit
    np.testing.assert_array_equal(clear, full[0])
    np.testing.assert_array_equal(partner, full[1])


def test_blends_past_their_deadline_are_certified():
    sc = opah.examples.scene("bug_trap")
    need, slack, pts = _rrt_connect_route(sc, 0, simplify=False)  # unsimplified: many corners
    assert len(pts) > 4
    late = route_segments(pts, sc.obstacles.core, need, slack, deadline=time.perf_counter() - 1)
    full = route_segments(pts, sc.obstacles.core, need, slack)
    for seg in late:
        assert seg.bound(sc.obstacles.core) >= need  # each segment certified
    path = opah.Path([s.curve() for s in late])
    assert path.segments[0].control_points[0].tolist() == sc.start.tolist()
    assert path.segments[-1].control_points[-1].tolist() == sc.goal.tolist()
    # Dense numpy check of the late path against the certificate's claim.
    u = np.linspace(0.0, 1.0, 4001)
    d = np.array([opah.scene.clearance.point_clearance(p, sc.obstacles) for p in path.evaluate(u)])
    assert d.min() >= sc.margin
    # One blend per reach pair, the longest that clears: not the geometry's smallest ones.
    assert len(late) <= len(full) + 2 * (len(pts) - 2)
    assert sum(s.length() for s in late) <= 1.05 * sum(s.length() for s in full)


def test_the_anytime_search_simplifies_within_its_budget():
    sc = opah.examples.scene("random_spheres")
    need = sc.margin + sc.tool_radius
    for budget in (0.03, 0.3):
        t0 = time.perf_counter()
        pts = anytime_route(
            sc.obstacles,
            sc.start,
            sc.goal,
            need,
            vertex_clearance=need + _slack(sc, need),
            time_budget=budget,
        )
        wall = time.perf_counter() - t0
        assert np.array_equal(pts[0], sc.start) and np.array_equal(pts[-1], sc.goal)
        # The vertex-shortcut passes may run past the end (a motion check per vertex each).
        assert wall <= _tolerance(budget), (budget, wall)


@pytest.mark.parametrize("mode", [True, "joint"])
def test_refine_past_its_deadline_stops_and_stays_certified(mode):
    from opah.planning.joint_refine import refine_joint
    from opah.planning.refine import refine

    r = opah.plan(paper(2), samples=500)
    fn = refine if mode is True else refine_joint
    out = fn(r.scenario, r.best, deadline=time.perf_counter() - 1.0)
    assert out.iterations <= 1 and "StopIteration" in out.message
    if out.improved:
        assert out.clearance >= r.scenario.margin
    full = fn(r.scenario, r.best)
    assert full.iterations > out.iterations


def test_cli_budget_is_the_plannings_not_the_first_imports():
    # A fresh process: scipy's clustering alone takes about 0.35 s to import, more than the
    # budget; `opah plan` imports it (and OMPL, NLopt) before the plan's clock starts.
    run = [sys.executable, "-m", "opah", "plan", "--samples", "100000", "--quiet"]
    r = subprocess.run([*run, "--time-budget", "0.3"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert "time budget 0.3 s:" in r.stdout and "status: ok" in r.stdout


def test_the_route_fit_counts_its_deadlines_from_the_stages_budget(warm_route, monkeypatch):
    import opah.planning.route as route

    seen: dict = {}
    blends, single = route.route_segments, route.single_segment

    def spy_blends(*args, deadline=None):
        seen["blends"] = deadline
        return blends(*args, deadline=deadline)

    def spy_single(*args, deadline=None, **kw):
        seen["single"] = deadline
        return single(*args, deadline=deadline, **kw)

    monkeypatch.setattr(route, "route_segments", spy_blends)
    monkeypatch.setattr(route, "single_segment", spy_single)
    budget = 0.6
    t0 = time.perf_counter()
    r = opah.plan(opah.examples.scene("wall_hole"), seed=0, time_budget=budget)
    assert r.ok
    # The ends of the stage's budget, not of the search's share of it (S less the fit's).
    # (The stage starts a little after t0; a fit timed from the search's end would be 25 %
    # early.)
    assert budget <= seen["blends"] - t0 <= budget + 0.05
    if "single" in seen:
        assert 0.95 * budget <= seen["single"] - t0 <= 0.95 * budget + 0.05
