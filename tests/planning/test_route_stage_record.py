"""What the route stage records (opah.planning.route.route_stage): its status, certificate,
settings and timings, with a tool radius, and when the fit fails."""

from __future__ import annotations

import re
import time

import numpy as np
import pytest

import opah
from opah.planning import route
from opah.planning.fit import FitError
from opah.planning.route import route_stage

pytest.importorskip("ompl")


@pytest.fixture(scope="module")
def with_tool():
    sc = opah.examples.scene("wall_hole").replace(tool_radius=0.005)
    t0 = time.perf_counter()
    stage = route_stage(sc, seed=1)
    return sc, stage, time.perf_counter() - t0


def test_a_route_with_a_tool_keeps_the_margin_plus_the_tool_radius(with_tool):
    sc, stage, _ = with_tool
    assert stage.ok and stage.reason is None
    path = opah.Path(stage.curves)
    cert = opah.clearance(path, sc.obstacles)  # the tool's centre line: no radius
    # The stage's certificate is the path's lower bound less the tool radius, ≥ the margin.
    assert stage.clearance == min(
        opah.clearance(c, sc.obstacles).lower_bound - sc.tool_radius for c in stage.curves
    )
    assert stage.clearance >= sc.margin
    assert cert.lower_bound - sc.tool_radius >= sc.margin
    np.testing.assert_array_equal(path.evaluate(0.0), sc.start)
    np.testing.assert_array_equal(path.evaluate(1.0), sc.goal)


def test_the_route_stage_records_its_settings_and_timings(with_tool):
    sc, stage, wall = with_tool
    s = stage.settings
    assert set(s) == {"seed", "segments", "family", "route"}
    assert (s["seed"], s["segments"], s["family"]) == (1, 0, "route")
    r = s["route"]
    assert set(r) == {"planner", "time_budget", "slack", "vertices", "routes", "fitted"}
    assert r["planner"] == "bitstar" and r["time_budget"] == route.DEFAULT_ROUTE_BUDGET
    assert r["slack"] == max(0.25 * (sc.margin + sc.tool_radius), 1e-3 * sc.chord)
    v = np.array(r["vertices"])
    np.testing.assert_array_equal(v[0], sc.start)
    np.testing.assert_array_equal(v[-1], sc.goal)
    assert r["routes"] == 1 and r["fitted"] >= 1
    t = stage.timings
    assert set(t) == {"ompl", "fit", "total"}
    assert 0 < t["ompl"] and 0 < t["fit"] and t["ompl"] + t["fit"] <= t["total"] <= wall
    path = opah.Path(stage.curves)
    full = stage.settings_for(path)
    assert full == {
        **s,
        "segments": len(stage.curves),
        "continuity": list(path.continuity),
        "clearance": stage.clearance,
    }


def test_a_fit_that_fails_is_an_infeasible_stage_with_its_reason(monkeypatch):
    sc = opah.examples.scene("wall_hole")

    def fail(*a, **k):
        raise FitError("route: the fit failed here")

    monkeypatch.setattr(route, "_fit_routes", fail)
    t0 = time.perf_counter()
    stage = route_stage(sc, seed=3)
    wall = time.perf_counter() - t0
    assert stage.status == "infeasible" and not stage.ok
    assert stage.reason == "route: the fit failed here"
    assert stage.curves == () and stage.clearance is None
    assert stage.settings["seed"] == 3 and stage.settings["segments"] == 0
    assert stage.settings["family"] == "route" and "route" not in stage.settings
    assert set(stage.timings) == {"ompl", "total"}
    assert 0 < stage.timings["ompl"] <= stage.timings["total"] <= wall


def test_a_given_planner_reaches_the_search(monkeypatch):
    sc = opah.examples.scene("wall_hole")
    seen = {}
    real = route._search

    def spy(sc_, need, slack, seed, time_budget, planner):
        seen.update(need=need, slack=slack, seed=seed, time_budget=time_budget, planner=planner)
        return real(sc_, need, slack, seed, time_budget, planner)

    monkeypatch.setattr(route, "_search", spy)
    stage = route_stage(sc.replace(tool_radius=0.001), seed=2, planner="rrtconnect")
    assert stage.ok and stage.settings["route"]["planner"] == "rrtconnect"
    assert seen["planner"] == "rrtconnect" and seen["seed"] == 2
    assert seen["need"] == sc.margin + 0.001 and seen["time_budget"] is None


def test_the_stage_logs_its_family_segments_certificate_and_time(caplog):
    sc = opah.Scenario(start=[0, 0, 0], goal=[3, 0, 0], obstacles=[], candidates="chord")
    with caplog.at_level("INFO", logger="opah.planning.route"):
        stage = route_stage(sc, seed=0)
    assert stage.ok and stage.settings["family"] == "straight"
    (line,) = [r.getMessage() for r in caplog.records if r.name == "opah.planning.route"]
    assert re.fullmatch(
        r"route: straight, 1 segment\(s\), certified clearance inf, in \d+\.\d{3} s", line
    ), line
