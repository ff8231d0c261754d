"""One comparison of a plan (the paper's Tables II/IV/VI) and the best/other flip on Pair."""

from __future__ import annotations

import numpy as np
import pytest

import opah
from opah.cli.plan import format_plan
from opah.paper import paper_placement
from opah.planning import Pair, comparison
from opah.robot import Placement, placement_for, register_placement

POLY = [[0.0, 0.0, 0.0], [1.0, 2.0, 0.0], [3.0, 2.0, 1.0], [4.0, 0.0, 0.0]]


def _pair(op, partner_op):
    a = opah.Curve(POLY, (0.1, 0.2, 0.3))
    b = opah.Curve(POLY, (-0.3, 0.5, 0.0))
    return Pair(3, a, b, op, partner_op, 0.7, 0.9)


@pytest.mark.parametrize(("op", "partner_op", "flip"), [(1.0, 2.0, False), (2.0, 1.0, True)])
def test_pair_flip_is_decided_once(op, partner_op, flip):
    p = _pair(op, partner_op)
    assert p.best_is_partner is flip
    assert p.best is (p.partner if flip else p.curve)
    assert p.other is (p.curve if flip else p.partner)
    assert (p.best_op, p.other_op) == (min(op, partner_op), max(op, partner_op))
    assert (p.best_clearance, p.other_clearance) == ((0.9, 0.7) if flip else (0.7, 0.9))


def test_a_tie_keeps_the_first_member():
    p = _pair(1.5, 1.5)
    assert not p.best_is_partner and p.best is p.curve


@pytest.fixture(scope="module")
def result():
    return opah.plan(opah.examples.paper(2), samples=300, refine=True)


def test_comparison_rows_name_the_flipped_members(result):
    c = comparison(result)
    assert c is result.comparison() or c == result.comparison()
    pr = result.pair
    m = len(result.scenario.index_pairs())
    k = pr.polygon
    # r_k is the polygon's r(λ), r_{k+m} its partner (1-based): the optimal one is whichever
    # has the smaller OP.
    names = {False: f"r_{k + 1}", True: f"r_{k + 1 + m}"}
    assert c.optimal.name == names[pr.best_is_partner]
    assert c.pair.name == names[not pr.best_is_partner]
    assert c.optimal.op == min(pr.op, pr.partner_op) and c.pair.op == max(pr.op, pr.partner_op)
    np.testing.assert_allclose(c.optimal.shape, pr.best.shape, rtol=0, atol=0)
    assert c.optimal.length == pytest.approx(pr.best.length(), rel=1e-15)
    assert [r.label.split(" ")[0] for r in c.rows] == [
        c.optimal.name,
        c.pair.name,
        "refined",
        "CBC",
    ]
    assert c.cbc.op == result.cbc["op"][k] and c.cbc_valid == bool(result.cbc["valid"][k])
    # The CLI table prints exactly these rows.
    text = format_plan(result)
    for r in c.rows:
        assert f"  {r.label:22s}" in text


def test_no_pair_no_comparison():
    bad = opah.plan(opah.examples.paper(1, margin=50.0), samples=20)
    assert bad.status == "infeasible" and bad.comparison() is None


def test_the_paper_examples_carry_their_placements_and_others_the_default():
    for k in (1, 2, 3):
        assert placement_for(opah.examples.paper(k)) == paper_placement(k)
    sc = opah.examples.paper(1, name="bench cell")
    assert placement_for(sc) == Placement("cm")
    sc = sc.replace(placement=Placement("mm", offset=(0.4, 0.0, 0.1)))
    assert placement_for(sc) == Placement("mm", offset=(0.4, 0.0, 0.1))
    with pytest.warns(DeprecationWarning):
        with pytest.raises(opah.OpahError, match="name"):
            register_placement("  ", Placement())
    with pytest.warns(DeprecationWarning):
        with pytest.raises(opah.OpahError, match="placement"):
            register_placement("x", "cm")
