"""The plan's JSON (opah.planning.codec.to_dict/to_json, PlanResult.to_json): its keys as
written, the values of the pair and the refinement, the reason, the route's path and the indent
kept through a round trip, and PlanResult.op. Each check was added for a mutant that
`make mutate` reported as surviving."""

from __future__ import annotations

import json
from dataclasses import fields

import numpy as np
import pytest

import opah
from opah.curve.path import Path
from opah.curve.smoothness import batch_smoothness
from opah.paper.examples import paper
from opah.planning.refinement import Refinement
from opah.planning.result import PlanResult

TOP = [
    "opah_result",
    "status",
    "reason",
    "best",
    "pair",
    "candidates",
    "cbc",
    "linkage",
    "counts",
    "refinement",
    "timings",
    "settings",
    "scenario",
    "path",
]
PAIR = ["polygon", "curve", "partner", "op", "partner_op", "op_sum", "clearance"]


@pytest.fixture(scope="module")
def refined() -> PlanResult:
    r = opah.plan(paper(1).replace(samples=300), keep=20, refine=True)
    assert r.refinement is not None and r.refinement["improved"]
    return r


def test_the_json_holds_the_pair_and_the_refinement_under_their_names(refined):
    d = json.loads(refined.to_json())
    assert list(d) == TOP and d["opah_result"] == 1 and d["reason"] is None
    p = refined.pair
    assert list(d["pair"]) == [*PAIR, "partner_clearance"]
    assert d["pair"]["op_sum"] == p.op_sum and d["pair"]["partner_clearance"] == p.partner_clearance
    assert d["pair"]["curve"] == {
        "control_points": p.curve.control_points.tolist(),
        "shape": list(p.curve.shape),
    }
    ref = d["refinement"]
    names = [f.name for f in fields(Refinement) if f.name != "curve"]
    assert set(ref) == {*names, "curve"} and ref["op"] == refined.refinement["op"]
    c = refined.refinement.curve
    assert ref["curve"] == {"control_points": c.control_points.tolist(), "shape": list(c.shape)}
    assert d["best"] == ref["curve"] and d["path"] is None


def test_a_round_trip_keeps_the_refinement_and_the_reason(refined):
    back = PlanResult.from_json(refined.to_json())
    assert back.refinement.curve.shape == refined.refinement.curve.shape
    assert back.best.shape == refined.best.shape != refined.pair.best.shape
    none = opah.plan(paper(1).replace(samples=200, margin=6.0), keep=20)
    assert PlanResult.from_json(none.to_json()).reason == none.reason is not None


def test_a_route_results_path_is_written_and_read_back():
    sc = opah.Scenario(start=[0, 0, 0], goal=[3, 0, 0], obstacles=[], candidates="chord")
    line = opah.Curve([[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]])
    routed = PlanResult("ok", sc, settings={"family": "via"}, route_path=Path([line]))
    d = json.loads(routed.to_json())
    assert d["path"] == Path([line]).to_dict() and d["pair"] is None
    back = PlanResult.from_json(routed.to_json())
    assert back.route_path is not None and len(back.route_path) == 1
    np.testing.assert_array_equal(back.route_path.segments[0].control_points, line.control_points)


def test_the_indent_is_the_callers(refined, tmp_path):
    flat, wide = refined.to_json(), refined.to_json(indent=2)
    assert "\n" not in flat and wide.startswith('{\n  "opah_result": 1,')
    assert json.loads(wide) == json.loads(flat)
    refined.to_json(tmp_path / "r.json", indent=2)
    assert (tmp_path / "r.json").read_text(encoding="utf-8") == wide + "\n"


def test_op_is_the_objectives_for_the_curve_on_its_polygon(refined):
    p = refined.pair
    assert refined.op(p.best) == pytest.approx(p.best_op, rel=1e-12)
    assert refined.op(p.other) == pytest.approx(p.other_op, rel=1e-12)


def test_op_computes_the_smoothness_terms_of_the_curve_it_is_given():
    # arc_jerk is not among Curve.metrics(): op must compute it for this curve's polygon and λ.
    sc = paper(1).replace(weights={"arc_jerk": 0.4, "length": 0.6})
    curve = opah.Curve(sc.polygons()[2], (0.3, -0.2, 0.5))
    smooth = batch_smoothness(curve.control_points, np.array([curve.shape]), domain="any")
    row = {**curve.metrics(), **{k: float(v[0]) for k, v in smooth.items()}}
    assert PlanResult("ok", sc).op(curve) == sc.objective.op(row)
    other = opah.Curve(sc.polygons()[5], (0.3, -0.2, 0.5))
    assert PlanResult("ok", sc).op(other) != PlanResult("ok", sc).op(curve)
