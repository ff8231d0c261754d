"""A result file read back (opah.planning.codec): a free pair's polygon against the scenario's
ends and control region, the stored best curve against the pair and the refinement; and what a
result answers without a pair (opah.planning.result). Each check was added for a mutant that
`make mutate` reported as surviving."""

from __future__ import annotations

import json

import numpy as np
import pytest

import opah
from opah import OpahError
from opah.curve.path import Path
from opah.paper.examples import paper
from opah.planning.codec import _ResultReader
from opah.planning.result import PlanResult

# hi − lo peaks at 11 (y) and hi + lo at 10 (x): a slack of 1.1e-11, not 1e-11.
REGION = {"type": "box", "low": [1.0, -5.0, 0.5], "high": [9.0, 6.0, 7.0]}


@pytest.fixture(scope="module")
def free_sc() -> opah.Scenario:
    return opah.Scenario.from_dict(
        {
            "start": [0, 0, 0],
            "goal": [10, 0, 0],
            "obstacles": [{"type": "sphere", "center": [5, 0, 0], "radius": 1.5}],
            "candidates": "free",
            "control_region": REGION,
        }
    )


def _check(cp, sc) -> None:
    _ResultReader("r.json").free_polygon(np.asarray(cp, dtype=float), sc, "pair.curve")


def test_a_free_polygon_may_touch_its_region_within_the_slack(free_sc):
    _check([[0, 0, 0], [1, -5, 0.5], [9, 6, 7], [10, 0, 0]], free_sc)  # on the corners
    slack = 1e-12 * 11.0
    _check([[0, 0, 0], [1 - 0.95 * slack, 0, 1], [9 + 0.95 * slack, 0, 1], [10, 0, 0]], free_sc)


@pytest.mark.parametrize(
    "inner",
    [
        [[1 - 2.2e-11, 0, 1], [5, 0, 1]],  # A below the region by twice the slack
        [[5, 0, 1], [5, 0, 0.0]],  # B below
        [[5, 0, 1], [5, 7.0, 1]],  # B above
        [[9.5, 0, 1], [5, 0, 1]],  # A above
    ],
)
def test_a_free_polygon_outside_its_region_is_refused(free_sc, inner):
    with pytest.raises(OpahError) as e:
        _check([[0, 0, 0], *inner, [10, 0, 0]], free_sc)
    assert str(e.value) == (
        "r.json: pair.curve.control_points: its inner points lie outside the control region "
        "(box low [1, -5, 0.5] high [9, 6, 7])"
    )


@pytest.mark.parametrize(
    "cp",
    [
        [[0, 0, 1e-9], [5, 0, 1], [5, 0, 1], [10, 0, 0]],  # the start moved
        [[0, 0, 0], [5, 0, 1], [5, 0, 1], [10, 0, 1e-9]],  # the goal moved
        [[0, 0, 0], [5, 0, 1], [10, 0, 0]],  # three points
    ],
)
def test_a_free_polygon_off_the_scenarios_ends_is_refused(free_sc, cp):
    with pytest.raises(OpahError) as e:
        _check(cp, free_sc)
    assert str(e.value) == (
        "r.json: pair.curve.control_points: does not run from the scenario's start to its goal"
    )


@pytest.fixture(scope="module")
def refined() -> dict:
    r = opah.plan(paper(1).replace(samples=300), keep=20, refine=True)
    assert r.refinement is not None and r.refinement["improved"]
    return json.loads(r.to_json())


def test_the_stored_best_is_the_refinements_curve(refined):
    assert PlanResult.from_json(json.dumps(refined)).best.shape == tuple(
        refined["refinement"]["curve"]["shape"]
    )
    edited = {**refined, "best": refined["pair"]["curve"]}  # the pair's, not the refinement's
    with pytest.raises(OpahError, match=r"best: is not the chosen pair's \(or the refinement's\)"):
        PlanResult.from_json(json.dumps(edited))


def test_best_may_be_left_out_where_there_is_none_and_is_checked_where_there_is():
    none = json.loads(opah.plan(paper(1).replace(samples=200, margin=6.0), keep=20).to_json())
    assert none["best"] is None
    del none["best"]
    assert PlanResult.from_json(json.dumps(none)).best is None
    with pytest.raises(OpahError, match=r"^result: best: "):
        PlanResult.from_json(json.dumps({**none, "best": "garbage"}))
    plain = json.loads(opah.plan(paper(1).replace(samples=300), keep=20).to_json())
    del plain["best"]
    with pytest.raises(OpahError, match=r"^result: best: is not the chosen pair's"):
        PlanResult.from_json(json.dumps(plain))


def test_is_clear_takes_the_tool_radius_off():
    r = opah.plan(paper(1).replace(samples=300), keep=20)
    exact = opah.clearance(r.best, r.scenario.obstacles).distance
    margin = r.scenario.margin
    assert exact > margin + 0.02
    near = r.scenario.replace(tool_radius=exact - margin - 0.01)  # 0.01 to spare
    over = r.scenario.replace(tool_radius=exact - margin + 0.01)  # 0.01 short
    assert PlanResult("ok", near).is_clear(r.best) is True
    assert PlanResult("ok", over).is_clear(r.best) is False


def test_a_route_result_has_no_pair_to_make_surfaces_of():
    sc = opah.Scenario(start=[0, 0, 0], goal=[3, 0, 0], obstacles=[], candidates="chord")
    line = opah.Curve([[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]])
    routed = PlanResult("ok", sc, settings={"family": "via"}, route_path=Path([line]))
    with pytest.raises(OpahError) as e:
        routed.surface()
    assert str(e.value) == (
        "the plan is a path of 1 segment(s) from the route stage (family 'via'), not a pair "
        "of curves: surfaces and the pair's joint motion need the paper's method (a scenario "
        "with point obstacles and no via points); the route's motion is path_trajectory() "
        "(opah motion)"
    )
    with pytest.raises(OpahError, match=r"\(family 'route'\)"):
        PlanResult("ok", sc, route_path=Path([line])).surface()  # no family recorded
    with pytest.raises(OpahError) as e:
        PlanResult("infeasible", sc, "nothing clears").surface()
    assert str(e.value) == "the plan is infeasible: nothing clears"
