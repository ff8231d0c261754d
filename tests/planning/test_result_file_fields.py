"""Every field of a result file read back (opah.planning.codec's reader): a required field
missing, a field of the wrong type, shape or range, and a stored value that is not its curve's,
each refused with the file and the field named word for word; the optional fields left out
read as empty; and a file read back keeps every value. The file is a real plan of the paper's
Example 1 (10 polygons), edited as a careless or hostile user would."""

from __future__ import annotations

import copy
import json
import re

import numpy as np
import pytest

import opah
from opah import OpahError
from opah.curve.path import Path
from opah.paper.examples import paper
from opah.planning.candidates import Candidates
from opah.planning.result import PlanResult


@pytest.fixture(scope="module")
def plan() -> PlanResult:
    return opah.plan(paper(1), samples=300, seed=0, keep=20)


@pytest.fixture
def d(plan) -> dict:
    return json.loads(plan.to_json())


def _error(d: dict) -> str:
    with pytest.raises(OpahError) as e:
        PlanResult.from_json(json.dumps(d))
    return str(e.value)


def _at(d: dict, path: str):
    node = d
    for key in path.split(".")[:-1]:
        node = node[key]
    return node, path.split(".")[-1]


def test_the_plan_read_here_has_the_shape_the_tests_assume(plan):
    assert plan.ok and len(plan.scenario.index_pairs()) == 10
    assert plan.pair.polygon == 1 and plan.pair.best_is_partner
    assert plan.pair.clearance < 1.45 < plan.pair.partner_clearance
    assert len(plan.candidates["op"]) == 20 and len(plan.cbc["valid"]) == 10
    assert plan.linkage.shape[1] == 4


@pytest.mark.parametrize(
    "path",
    [
        "status",
        "scenario",
        "pair.polygon",
        "pair.op",
        "pair.partner_op",
        "pair.clearance",
        "pair.partner_clearance",
        "pair.curve",
        "pair.partner",
        "pair.curve.shape",
        "pair.curve.control_points",
        "pair.partner.shape",
        "pair.partner.control_points",
        "best.shape",
        "best.control_points",
    ],
)
def test_a_missing_field_is_named(d, path):
    node, key = _at(d, path)
    del node[key]
    assert _error(d) == f"result: {path}: missing"


def test_the_optional_fields_left_out_or_null_read_as_empty(d, plan):
    for key in ("reason", "candidates", "cbc", "linkage", "counts", "refinement", "path"):
        del d[key]
    d["timings"], d["settings"] = None, None
    r = PlanResult.from_json(json.dumps(d))
    assert r.reason is None and r.linkage is None and r.refinement is None
    assert r.route_path is None and r.timings == {} and r.settings == {}
    assert dict(r.candidates) == {} and dict(r.cbc) == {} and dict(r.counts) == {}
    assert r.pair == plan.pair
    del d["timings"], d["settings"]
    r = PlanResult.from_json(json.dumps(d))
    assert r.timings == {} and r.settings == {}


def test_empty_tables_read_as_empty(d):
    d.update(candidates={}, cbc={}, counts={})
    r = PlanResult.from_json(json.dumps(d))
    assert dict(r.candidates) == {} and dict(r.cbc) == {} and dict(r.counts) == {}


EDITS = [
    ("status", "maybe", """status: expected "ok" or "infeasible", got 'maybe'"""),
    ("reason", 5, "reason: expected text, got 5"),
    ("scenario", [], "scenario: expected a table, got list"),
    ("scenario.units", "furlong", "scenario: units: expected one of m, dm, cm, mm, got 'furlong'"),
    ("pair.polygon", -1, "pair.polygon: expected a polygon index in [0, 10), got -1"),
    ("pair.polygon", 10, "pair.polygon: expected a polygon index in [0, 10), got 10"),
    ("pair.polygon", 1.0, "pair.polygon: expected an integer, got 1.0"),
    (
        "pair.polygon",
        0,
        "pair.curve.control_points: not the control points of the scenario's polygon 0",
    ),
    (
        "pair.polygon",
        9,
        "pair.curve.control_points: not the control points of the scenario's polygon 9",
    ),
    ("pair.op", "x", "pair.op: expected a number, got 'x'"),
    ("pair.partner_op", True, "pair.partner_op: expected a number, got True"),
    ("pair.clearance", None, "pair.clearance: expected a number, got None"),
    ("pair.partner_clearance", "1", "pair.partner_clearance: expected a number, got '1'"),
    ("pair.curve", None, "pair: both curves of the pair are needed"),
    ("pair.partner", None, "pair: both curves of the pair are needed"),
    ("pair.curve.shape", [0.1, 0.2], "pair.curve.shape: expected 3 rows, got 2"),
    ("refinement", [], "refinement: expected a table, got list"),
    ("refinement", {"improved": 1}, "refinement.improved: expected true or false, got 1"),
    ("refinement", {"op": "x"}, "refinement.op: expected a number, got 'x'"),
    ("refinement", {"length": float("nan")}, "refinement.length: must be finite, got nan"),
    ("refinement", {"clearance": True}, "refinement.clearance: expected a number, got True"),
    ("refinement", {"shape": [1, 2]}, "refinement.shape: expected 3 rows, got 2"),
    ("candidates", [], "candidates: expected a table, got list"),
    ("candidates.op", 5, "candidates.op: expected a column (a list), got 5"),
    ("candidates.shape", [0.0] * 20, "candidates.shape: expected a 2-D array, got shape (20,)"),
    (
        "candidates.shape",
        [[0.0, 0.0]] * 20,
        "candidates.shape: expected 3 columns, got shape (20, 2)",
    ),
    (
        "candidates.partner_shape",
        [0.0] * 20,
        "candidates.partner_shape: expected a 2-D array, got shape (20,)",
    ),
    (
        "candidates.partner_shape",
        [[0.0, 0.0]] * 20,
        "candidates.partner_shape: expected 3 columns, got shape (20, 2)",
    ),
    (
        "candidates.is_candidate",
        [[True]] * 20,
        "candidates.is_candidate: expected a 1-D array, got shape (20, 1)",
    ),
    (
        "candidates.polygon",
        [[1]] * 20,
        "candidates.polygon: expected a 1-D array, got shape (20, 1)",
    ),
    (
        "candidates.cluster",
        [[1]] * 20,
        "candidates.cluster: expected a 1-D array, got shape (20, 1)",
    ),
    (
        "candidates.partner_cluster",
        [[1]] * 20,
        "candidates.partner_cluster: expected a 1-D array, got shape (20, 1)",
    ),
    (
        "candidates.a",
        [[0.0, 0.0, 0.0]] * 20,
        "candidates.a: only a free result's table has A and B",
    ),
    (
        "candidates.b",
        [[0.0, 0.0, 0.0]] * 20,
        "candidates.b: only a free result's table has A and B",
    ),
    ("cbc", "x", "cbc: expected a table, got str"),
    ("counts", 3, "counts: expected a table, got int"),
    ("linkage", [0.0] * 4, "linkage: expected a 2-D array, got shape (4,)"),
    ("linkage", [[0.0] * 3] * 3, "linkage: expected 4 columns, got shape (3, 3)"),
    ("timings", [], "timings: expected a table, got list"),
    ("timings", "", "timings: expected a table, got str"),
    ("settings", 0, "settings: expected a table, got int"),
    ("settings", 5, "settings: expected a table, got int"),
    ("settings.arm_clearance", "x", "settings.arm_clearance: expected a table, got str"),
    ("settings.arm_clearance", [1], "settings.arm_clearance: expected a table, got list"),
]


@pytest.mark.parametrize(("path", "value", "message"), EDITS)
def test_a_field_of_the_wrong_type_shape_or_range_is_named_word_for_word(d, path, value, message):
    node, key = _at(d, path)
    node[key] = value
    assert _error(d) == f"result: {message}"


# Only the columns the reader knows as flags (is_candidate, valid) are true/false; the others
# are numbers, and the index columns integers.
WRONG_KIND = [
    ("candidates", "polygon", 20, 1.0, "[1.0, 1.0"),
    ("candidates", "cluster", 20, 1.0, "[1.0, 1.0"),
    ("candidates", "partner_cluster", 20, 1.0, "[1.0, 1.0"),
    ("candidates", "is_candidate", 20, 1, "[1, 1"),
    ("candidates", "length", 20, True, "[True, True"),
    ("candidates", "op_sum", 20, "x", "['x', 'x'"),
    ("cbc", "valid", 10, 1, "[1, 1"),
    ("cbc", "polygon", 10, 1.0, "[1.0, 1.0"),
    ("cbc", "length", 10, True, "[True, True"),
    ("counts", "valid_curves", 10, True, "[True, True"),
]


@pytest.mark.parametrize(("table", "column", "n", "value", "shown"), WRONG_KIND)
def test_a_column_of_the_wrong_kind_is_named(d, table, column, n, value, shown):
    d[table][column] = [value] * n
    want = f"result: {table}.{column}: expected an array of numbers, got {shown}"
    assert _error(d).startswith(want)


def test_a_column_of_another_length_is_named(d):
    d["candidates"]["op"].pop()
    assert _error(d) == "result: candidates.op: expected 20 rows like the other columns, got 19"


@pytest.mark.parametrize("table", ["cbc", "counts"])
def test_a_per_polygon_table_has_one_row_per_polygon(d, table):
    for column in d[table].values():
        column.pop()  # 9 rows, alike: only the polygon count can tell
    first = next(iter(d[table]))
    assert _error(d) == f"result: {table}.{first}: expected 10 rows like the other columns, got 9"


@pytest.mark.parametrize(("value", "ok"), [(-1, False), (0, True), (9, True), (10, False)])
def test_a_candidates_polygon_is_an_index_of_the_scenarios(d, value, ok):
    d["candidates"]["polygon"][3] = value
    if ok:
        assert PlanResult.from_json(json.dumps(d)).candidates["polygon"][3] == value
    else:
        assert _error(d) == "result: candidates.polygon[3]: expected an index in [0, 10)"


@pytest.mark.parametrize(
    "field", ["pair.op", "pair.partner_op", "pair.clearance", "pair.partner_clearance"]
)
def test_a_stored_value_that_is_not_its_curves_is_named_with_the_true_one(d, plan, field):
    node, key = _at(d, field)
    true = node[key]
    node[key] = true * 1.01
    what = "OP" if field.endswith("op") else "certified clearance"
    got = _error(d)
    m = re.fullmatch(
        rf"result: {re.escape(field)}: {re.escape(repr(true * 1.01))} is not the {what} of its "
        r"curve \((.+)\)",
        got,
    )
    assert m is not None, got
    assert float(m.group(1)) == pytest.approx(true, rel=1e-9)


def test_a_pair_that_no_longer_keeps_a_raised_margin_is_refused(d):
    d["scenario"]["margin"] = 1.45  # between the curve's clearance 1.43 and the partner's 1.49
    assert _error(d) == "result: pair.curve: does not keep the scenario's margin 1.45"


def test_the_partner_is_checked_against_the_margin_too(d):
    p = d["pair"]
    # The two members swapped: the same pair and best, the curve now the one that clears 1.45.
    p["curve"], p["partner"] = p["partner"], p["curve"]
    p["op"], p["partner_op"] = p["partner_op"], p["op"]
    p["clearance"], p["partner_clearance"] = p["partner_clearance"], p["clearance"]
    assert PlanResult.from_json(json.dumps(d)).pair.best.shape == tuple(d["best"]["shape"])
    d["scenario"]["margin"] = 1.45
    assert _error(d) == "result: pair.partner: does not keep the scenario's margin 1.45"


def test_an_ok_result_needs_a_pair_or_a_path_and_an_infeasible_one_does_not(d):
    d.update(pair=None, best=None)
    want = 'result: pair: missing (a result with status "ok" has a chosen pair or a path)'
    assert _error(d) == want
    d["pair"] = {}  # an empty table is no pair either
    assert _error(d) == want
    d.update(status="infeasible", reason="nothing clears")
    r = PlanResult.from_json(json.dumps(d))
    assert r.status == "infeasible" and r.pair is None and r.reason == "nothing clears"
    del d["pair"], d["best"]  # both optional: an infeasible file may leave them out
    r = PlanResult.from_json(json.dumps(d))
    assert r.status == "infeasible" and r.pair is None and r.best is None


def test_a_refinements_curve_is_checked_on_the_pairs_polygon(d, plan):
    other = plan.scenario.polygons()[2]
    d["refinement"] = {"curve": {"control_points": other.tolist(), "shape": [0.0, 0.0, 0.0]}}
    assert _error(d) == (
        "result: refinement.curve.control_points: not the control points of the scenario's "
        "polygon 1"
    )
    own = plan.scenario.polygons()[1]
    d["refinement"] = {"curve": {"control_points": own.tolist(), "shape": [-5.0, 0.0, 0.0]}}
    assert _error(d).startswith("result: refinement.curve.shape[0]: λ1 = -5.0 is outside")


def test_a_refinement_that_did_not_improve_keeps_the_pairs_best(d, plan):
    own = plan.scenario.polygons()[1]
    d["refinement"] = {
        "improved": False,
        "op": 1.0,
        "length": 2,
        "clearance": 3.0,
        "shape": [0.1, 0.2, 0.3],
        "curve": {"control_points": own.tolist(), "shape": [0.1, 0.2, 0.3]},
    }
    r = PlanResult.from_json(json.dumps(d))
    assert r.best.shape == plan.best.shape
    assert r.refinement["op"] == 1.0 and r.refinement["length"] == 2
    assert r.refinement.curve.shape == (0.1, 0.2, 0.3)


def test_a_file_read_back_keeps_every_value(d, plan, tmp_path):
    p = tmp_path / "result.json"
    p.write_text(json.dumps(d))
    r = PlanResult.from_json(p)
    assert r.status == "ok" and r.reason is None and r.scenario == plan.scenario
    assert isinstance(r.candidates, Candidates) and r.candidates.csv() == plan.candidates.csv()
    assert r.pair == plan.pair
    assert r.timings == d["timings"] and r.settings == d["settings"]
    for k, v in plan.candidates.items():
        np.testing.assert_array_equal(r.candidates[k], v)
        assert r.candidates[k].dtype.kind == np.asarray(v).dtype.kind, k
    for table in ("cbc", "counts"):
        for k, v in getattr(plan, table).items():
            np.testing.assert_array_equal(getattr(r, table)[k], v)
    np.testing.assert_array_equal(r.linkage, plan.linkage)
    assert r.to_dict() == json.loads(json.dumps(d))


def test_integer_linkage_rows_read_as_floats(d):
    d["linkage"] = [[int(x) for x in row] for row in d["linkage"]]
    assert PlanResult.from_json(json.dumps(d)).linkage.dtype == np.float64


def test_a_damaged_file_is_named_by_its_path(d, tmp_path):
    d["pair"]["op"] = "x"
    p = tmp_path / "edited.json"
    p.write_text(json.dumps(d))
    with pytest.raises(OpahError) as e:
        PlanResult.from_json(p)
    assert str(e.value) == f"{p}: pair.op: expected a number, got 'x'"
    d["scenario"]["units"] = "furlong"
    p.write_text(json.dumps(copy.deepcopy(d)))
    with pytest.raises(OpahError) as e:
        PlanResult.from_json(p)
    assert type(e.value) is OpahError
    assert str(e.value) == f"{p}: scenario: units: expected one of m, dm, cm, mm, got 'furlong'"


def _route(*segments) -> PlanResult:
    sc = opah.Scenario(start=[0, 0, 0], goal=[3, 0, 0], obstacles=[], candidates="chord")
    curves = [opah.Curve(s) for s in segments]
    return PlanResult("ok", sc, settings={"family": "via"}, route_path=Path(curves))


LINE = [[0.0, 0, 0], [1.0, 0, 0], [2.0, 0, 0], [3.0, 0, 0]]
BENT = {
    "control_points": [[0.0, 0, 0], [1.0, 0.5, 0], [2.0, 0, 0], [3.0, 0, 0]],
    "shape": [0, 0, 0],
}


def test_a_one_segment_routes_best_is_its_segment():
    d = json.loads(_route(LINE).to_json())
    assert d["best"] == {"control_points": LINE, "shape": [0.0, 0.0, 0.0]}
    np.testing.assert_array_equal(PlanResult.from_json(json.dumps(d)).best.control_points, LINE)
    for best in (BENT, None):
        assert _error({**d, "best": best}) == (
            "result: best: is not the chosen pair's (or the refinement's) optimal curve"
        )


def test_a_route_of_two_segments_has_no_best():
    halves = ([[0.0, 0, 0], [0.5, 0, 0], [1.0, 0, 0], [1.5, 0, 0]],
              [[1.5, 0, 0], [2.0, 0, 0], [2.5, 0, 0], [3.0, 0, 0]])  # fmt: skip
    d = json.loads(_route(*halves).to_json())
    assert d["best"] is None and PlanResult.from_json(json.dumps(d)).best is None
    first = {"control_points": halves[0], "shape": [0.0, 0.0, 0.0]}
    assert _error({**d, "best": first}) == (
        "result: best: is not the chosen pair's (or the refinement's) optimal curve"
    )


def _consistent(d: dict, plan, member: str, cp, shape) -> None:
    """Replace a pair member by (cp, shape) with its own OP and certified clearance, so that
    only the domain and polygon checks can tell."""
    curve = opah.Curve(cp, shape, domain="any")
    sc = plan.scenario
    op = float(sc.objective.op(curve.metrics(), curve.control_points, curve.shape))
    clear = float(
        opah.batch_clearance(
            curve.control_points, np.array([shape]), sc.obstacles, sc.tool_radius, domain="any"
        )[0]
    )
    key = "" if member == "curve" else "partner_"
    d["pair"][member] = {"control_points": np.asarray(cp).tolist(), "shape": list(shape)}
    d["pair"][f"{key}op"], d["pair"][f"{key}clearance"] = op, clear


@pytest.mark.parametrize("member", ["curve", "partner"])
def test_a_members_shape_outside_the_box_is_refused_even_with_its_own_values(d, plan, member):
    box = plan.scenario.shape_box
    shape = list(getattr(plan.pair, member).shape)
    shape[1] = box.high[1] + 0.5
    _consistent(d, plan, member, getattr(plan.pair, member).control_points, shape)
    assert _error(d) == (
        f"result: pair.{member}.shape[1]: λ2 = {shape[1]!r} is outside the scenario's "
        f"shape_box [{box.low[1]:g}, {box.high[1]:g}]"
    )


@pytest.mark.parametrize("member", ["curve", "partner"])
def test_a_member_on_another_polygon_is_refused_even_with_its_own_values(d, plan, member):
    other = plan.scenario.polygons()[4]
    _consistent(d, plan, member, other, getattr(plan.pair, member).shape)
    assert _error(d) == (
        f"result: pair.{member}.control_points: not the control points of the scenario's polygon 1"
    )


def test_a_refinements_shape_is_three_numbers_in_a_row(d):
    d["refinement"] = {"shape": [[0.1], [0.2], [0.3]]}  # three rows, but not one λ
    assert _error(d) == "result: refinement.shape: expected a 1-D array, got shape (3, 1)"


@pytest.fixture(scope="module")
def free_text() -> str:
    sc = opah.Scenario.from_dict(
        {
            "start": [0, 0, 0],
            "goal": [10, 0, 0],
            "obstacles": [{"type": "sphere", "center": [5, 0, 0], "radius": 1.5}],
            "candidates": "free",
            "control_region": {"type": "box", "low": [1, -5, 0.5], "high": [9, 6, 7]},
            "samples": 200,
        }
    )
    r = opah.plan(sc, keep=10)
    assert r.ok and len(r.candidates["a"]) == 10
    return r.to_json()


@pytest.mark.parametrize("column", ["a", "b"])
def test_a_free_results_inner_points_are_rows_of_three_numbers(free_text, column):
    d = json.loads(free_text)
    d["candidates"][column] = [1.0] * 10
    assert _error(d) == f"result: candidates.{column}: expected a 2-D array, got shape (10,)"
    d["candidates"][column] = [[1.0, 1.0]] * 10
    assert _error(d) == f"result: candidates.{column}: expected 3 columns, got shape (10, 2)"
    d["candidates"][column] = [[True] * 3] * 10
    assert _error(d).startswith(f"result: candidates.{column}: expected an array of numbers")
    del d["candidates"][column]
    assert _error(d) == (
        f"result: candidates.{column}: missing (a free result's table has A and B)"
    )


@pytest.mark.parametrize("member", ["curve", "partner"])
def test_a_members_shape_on_the_boxs_bounds_is_read(d, plan, member):
    box = plan.scenario.shape_box
    cp = getattr(plan.pair, member).control_points
    for k, side in ((1, box.high), (0, box.low)):
        shape = list(getattr(plan.pair, member).shape)
        shape[k] = side[k]
        _consistent(d, plan, member, cp, shape)
        p = d["pair"]
        d["best"] = p["partner"] if p["partner_op"] < p["op"] else p["curve"]
        assert getattr(PlanResult.from_json(json.dumps(d)).pair, member).shape[k] == side[k]


def test_a_curves_control_points_and_shape_are_named_when_malformed(d, plan):
    d["pair"]["curve"]["control_points"] = "x"
    assert _error(d).startswith("result: pair.curve.control_points: expected an array of numbers")
    d["pair"]["curve"]["control_points"] = plan.pair.curve.control_points.tolist()
    d["pair"]["curve"]["shape"] = [[0.1], [0.2], [0.3]]
    assert _error(d) == "result: pair.curve.shape: expected a 1-D array, got shape (3, 1)"
    d["pair"]["curve"]["shape"] = list(plan.pair.curve.shape)
    d["pair"]["curve"]["control_points"] = plan.pair.curve.control_points.tolist()[:3]
    with pytest.raises(OpahError) as e:
        opah.Curve(plan.pair.curve.control_points[:3], plan.pair.curve.shape, domain="any")
    assert _error(d) == f"result: pair.curve: {e.value}"


def test_a_members_control_points_moved_by_1e_10_are_refused_even_with_its_own_values(d, plan):
    cp = plan.pair.partner.control_points * (1 + 1e-10)  # ~3e-9 here, far above 1e-12 × |cp|
    _consistent(d, plan, "partner", cp, plan.pair.partner.shape)
    d["best"] = d["pair"]["partner"]
    assert _error(d) == (
        "result: pair.partner.control_points: not the control points of the scenario's polygon 1"
    )
