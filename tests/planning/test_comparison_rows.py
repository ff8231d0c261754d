"""Every row of a plan's comparison (opah.planning.comparison, the paper's Tables II/IV/VI):
its label word for word, its name, λ, length, OP and clearance, for a pair whose optimal
member is either curve, with a refinement that improved, one that did not, a joint one, and
none; and the row's dict. Lengths are checked against a dense numpy polyline of the curve."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

import opah
from opah.planning import Pair, comparison
from opah.planning.refinement import Refinement

POLY = [[0.0, 0.0, 0.0], [1.0, 2.0, 0.0], [3.0, 2.0, 1.0], [4.0, 0.0, 0.0]]
CBC = {
    "length": np.array([10.0, 11.0, 12.0, 13.0]),
    "op": np.array([0.1, 0.2, 0.3, 0.4]),
    "clearance": np.array([1.5, 2.5, 3.5, 4.5]),
    "valid": np.array([True, False, True, False]),
}


def _length(curve: opah.Curve) -> float:
    """Arc length of a dense polyline (numpy), within 1e-9 of the true length here."""
    pts = curve.evaluate(np.linspace(0.0, 1.0, 20001))
    return float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())


def _plan(op, partner_op, refinement=None, polygon=2):
    a = opah.Curve(POLY, (0.1, 0.2, 0.3))
    b = opah.Curve(POLY, (-0.3, 0.5, 0.0))
    pair = Pair(polygon, a, b, op, partner_op, 0.7, 0.9)
    # curve_name as PlanResult's for 4 polygons: r_k for polygon k − 1, r_{k+4} its partner.
    return SimpleNamespace(
        pair=pair,
        refinement=refinement,
        cbc=CBC,
        curve_name=lambda k, partner=False: f"r_{k + 1 + (4 if partner else 0)}",
    )


@pytest.mark.parametrize(("op", "partner_op", "flip"), [(1.0, 2.0, False), (2.0, 1.0, True)])
def test_the_optimal_and_pair_rows_are_the_members_by_op(op, partner_op, flip):
    plan = _plan(op, partner_op)
    c = comparison(plan)
    a, b = plan.pair.curve, plan.pair.partner
    best, other = (b, a) if flip else (a, b)
    names = ("r_7", "r_3") if flip else ("r_3", "r_7")
    assert c.polygon == 2 and c.refined is None
    assert c.optimal.label == f"{names[0]} (optimal)" and c.optimal.name == names[0]
    assert c.pair.label == f"{names[1]} (its pair)" and c.pair.name == names[1]
    assert c.optimal.shape == best.shape and c.pair.shape == other.shape
    assert c.optimal.length == pytest.approx(_length(best), rel=1e-9)
    assert c.pair.length == pytest.approx(_length(other), rel=1e-9)
    assert (c.optimal.op, c.pair.op) == (1.0, 2.0)
    assert (c.optimal.clearance, c.pair.clearance) == ((0.9, 0.7) if flip else (0.7, 0.9))
    assert c.rows == (c.optimal, c.pair, c.cbc)


def test_the_cbc_row_is_the_pairs_polygons():
    c = comparison(_plan(1.0, 2.0, polygon=1))
    assert c.cbc.label == "CBC" and c.cbc.name is None and c.cbc.shape == (0.0, 0.0, 0.0)
    assert (c.cbc.length, c.cbc.op, c.cbc.clearance) == (11.0, 0.2, 2.5)
    assert c.cbc_valid is False
    c = comparison(_plan(1.0, 2.0, polygon=2))
    assert (c.cbc.length, c.cbc.op, c.cbc.clearance, c.cbc_valid) == (12.0, 0.3, 3.5, True)
    assert type(c.cbc.length) is float and type(c.cbc_valid) is bool


def _refinement(improved: bool, mode: str = "lambda") -> Refinement:
    curve = opah.Curve(POLY, (0.05, 0.1, 0.2))
    return Refinement(
        op=np.float64(0.75),
        length=np.float64(5.25),
        clearance=np.float64(1.125),
        shape=np.array([0.05, 0.1, 0.2]),
        improved=improved,
        mode=mode,
        curve=curve,
    )


@pytest.mark.parametrize(
    ("improved", "mode", "label"),
    [
        (True, "lambda", "refined"),
        (False, "lambda", "refined (no gain)"),
        (True, "joint", "refined, A B λ"),
        (False, "joint", "refined, A B λ (no gain)"),
    ],
)
def test_the_refined_row_says_how_it_was_refined_and_whether_it_gained(improved, mode, label):
    c = comparison(_plan(1.0, 2.0, _refinement(improved, mode)))
    r = c.refined
    assert r.label == label and r.name is None
    assert r.shape == (0.05, 0.1, 0.2) and (r.length, r.op, r.clearance) == (5.25, 0.75, 1.125)
    assert all(type(x) is float for x in (*r.shape, r.length, r.op, r.clearance))
    assert c.rows == (c.optimal, c.pair, r, c.cbc)


def test_a_row_as_a_dict_has_the_reports_keys():
    row = comparison(_plan(1.0, 2.0)).optimal
    assert row.to_dict() == {
        "label": "r_3 (optimal)",
        "shape": (0.1, 0.2, 0.3),
        "length": row.length,
        "op": 1.0,
        "clearance": 0.7,
    }


def test_no_pair_no_comparison():
    assert comparison(SimpleNamespace(pair=None)) is None
