"""The chord family's result (opah.planning.families.chord_stage): the one curve's counts,
settings and timings, its one-row candidates table, and the whole-arm check on it. Each check
was added for a mutant that `make mutate` reported as surviving."""

from __future__ import annotations

import numpy as np
import pytest

import opah
from opah.paper.examples import paper


def test_a_clear_chord_is_one_curve_one_candidate_row_and_the_pair():
    sc = paper(1).replace(candidates="chord")
    r = opah.plan(sc)
    assert r.status == "ok" and r.scenario.candidates == "chord"
    s = r.settings
    assert (s["family"], s["curves"], s["evaluated_pairs"]) == ("chord", 1, 1)
    assert r.counts["valid_curves"].tolist() == [1] and r.counts["valid_pairs"].tolist() == [1]
    assert 0.0 <= r.timings["chord"] <= r.timings["total"]
    t = r.candidates
    assert t.rows == 1 and t.polygon.tolist() == [0] and t.sample.tolist() == [0]
    assert np.array_equal(t.shape, np.zeros((1, 3))) and np.array_equal(t.partner_shape, t.shape)
    chord = float(np.linalg.norm(np.subtract(sc.goal, sc.start)))
    assert t.length[0] == pytest.approx(chord, rel=1e-12) and t.partner_length[0] == t.length[0]
    assert t.op_sum[0] == 2 * t.op[0] and t.op[0] == t.partner_op[0] == r.pair.op
    assert t.clearance[0] == r.cbc["clearance"][0] == r.pair.clearance
    assert t.partner_clearance[0] == t.clearance[0] == r.pair.partner_clearance
    assert t.is_candidate.tolist() == [True]
    assert t.cluster.tolist() == [0] and t.partner_cluster.tolist() == [0]
    assert r.best.domain == "any" and r.best.shape == (0.0, 0.0, 0.0)
    assert r.best.length() == pytest.approx(chord, rel=1e-12)


def test_a_blocked_chord_counts_no_valid_curve():
    sphere = {"type": "sphere", "center": [5.0, 0.2, 0.0], "radius": 1.0}
    sc = opah.Scenario(start=[0, 0, 0], goal=[10, 0, 0], obstacles=[sphere], candidates="chord")
    r = opah.plan(sc)
    assert r.status == "infeasible" and r.pair is None and r.candidates.rows == 0
    assert (r.settings["curves"], r.settings["evaluated_pairs"]) == (1, 0)
    assert r.counts["valid_curves"].tolist() == [0] and r.counts["valid_pairs"].tolist() == [0]


def test_the_chord_through_the_whole_arm_check_passes_in_free_space():
    far = {"type": "sphere", "center": [-0.6, 0.0, 0.3], "radius": 0.05}
    sc = opah.Scenario(
        start=[0.45, -0.2, 0.3],
        goal=[0.45, 0.2, 0.3],
        obstacles=[far],
        candidates="chord",
        units="m",
    )
    r = opah.plan(sc, arm_clearance=0.01)
    assert r.status == "ok" and r.reason is None and r.candidates.rows == 1
    arm = r.settings["arm_clearance"]
    assert arm["chosen"] == 0 and arm["margin"] == 0.01 and arm["attempts"][0]["status"] == "clear"
    assert r.timings["arm_motion"] > 0.0 and r.timings["arm_clearance"] > 0.0


def test_a_chord_the_arm_cannot_follow_is_infeasible_with_the_arms_reason():
    # Example 1's chord at a 0 mm arm margin: the bracelet enters obstacles[4].
    r = opah.plan(paper(1).replace(candidates="chord"), arm_clearance=0.0)
    assert r.status == "infeasible" and r.pair is None
    assert r.reason.startswith("no pair candidate keeps the arm 0.0 mm clear: row 0 ")
    assert "enters obstacles[4]" in r.reason
    assert r.candidates.rows == 1 and r.settings["arm_clearance"]["chosen"] is None
    assert r.settings["arm_clearance"]["attempts"][0]["row"] == 0
