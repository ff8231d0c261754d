"""``plan(..., refine="joint")``: inner control points and λ refined together, certified.

Independent checks: the refined curve's clearance is bracketed by a dense numpy sampling of
its points against the obstacles (a sampled minimum can only overstate the true one), the O_d
rule of the refinement agrees with the core's own O_d on an unmoved polygon, and two runs give
the same bits.
"""

from __future__ import annotations

import numpy as np
import pytest

import opah
from opah.paper.examples import paper
from opah.planning.joint_refine import distance_objective


def _sampled_clearance(curve, points, spheres=()):
    r = curve.evaluate(np.linspace(0, 1, 200_001))
    d = np.linalg.norm(r[:, None, :] - points[None], axis=2).min()
    for c, rad in spheres:
        d = min(d, np.linalg.norm(r - c, axis=1).min() - rad)
    return d


def test_joint_refinement_lowers_op_and_stays_certified_on_a_blocked_chord():
    # A sphere on the chord of Example 2: the refinement cannot fall back onto the segment.
    sc0 = paper(2)
    mid = (sc0.start + sc0.goal) / 2
    sphere = opah.scene.Sphere(mid, 1.0)
    sc = sc0.replace(obstacles=[*sc0.obstacles, sphere])
    r = opah.plan(sc, samples=500, refine="joint")
    ref = r.refinement
    assert ref.mode == "joint" and ref.improved and ref.op < ref.sample_op
    c = ref.curve
    assert r.best is c
    np.testing.assert_array_equal(c.control_points[[0, 3]], [sc.start, sc.goal])
    assert ref.clearance >= sc.margin
    sampled = _sampled_clearance(c, sc.waypoints, [(mid, 1.0)])
    # Certified ≤ true ≤ sampled; the sampling's own gap is below 1e-6 here.
    assert ref.clearance <= sampled + 1e-9 and sampled - ref.clearance <= 1e-4
    again = opah.plan(sc, samples=500, refine="joint").refinement
    assert again.curve == c and again.op == ref.op  # deterministic, bit for bit


def test_joint_refinement_on_a_clear_chord_approaches_it():
    r = opah.plan(paper(3), samples=500, refine="joint")
    ref = r.refinement
    assert ref.improved and ref.clearance >= 0.5
    chord = float(np.linalg.norm(r.scenario.goal - r.scenario.start))
    assert chord <= ref.length <= 1.001 * chord < ref.sample_length


def test_the_distance_rule_matches_the_core_on_an_unmoved_polygon():
    sc = paper(1)
    for k in (0, 3, 7):
        c = opah.Curve(sc.polygons()[k], (-0.5, 0.7, 1.2), domain="any")
        want = c.metrics()["distance_objective"]
        assert distance_objective(c, c.control_points) == pytest.approx(want, rel=1e-11)


def test_a_bad_refine_mode_names_the_argument():
    with pytest.raises(opah.OpahError, match="refine"):
        opah.plan(paper(1), samples=10, refine="both")
