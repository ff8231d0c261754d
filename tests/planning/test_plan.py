"""opah.plan on the paper's Example 1, re-verified independently, and its failure modes."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

import opah
from opah.curve.reference import ReferenceCurve
from opah.paper.examples import paper
from opah.scene import Sphere


@pytest.fixture(scope="module")
def example1():
    return opah.plan(paper(1), samples=3000, seed=1)


def brute_force_clearance(curve, points) -> float:
    """Min distance from the curve to point obstacles: dense samples, then local refinement."""
    t = np.linspace(0, 1, 20001)
    r = curve.evaluate(t)
    d = np.linalg.norm(r[:, None, :] - points[None, :, :], axis=2)  # (t, obstacle)
    best = np.inf
    for j in range(len(points)):
        i = int(np.argmin(d[:, j]))
        lo, hi = t[max(i - 1, 0)], t[min(i + 1, len(t) - 1)]
        res = minimize_scalar(
            lambda u, j=j: float(np.linalg.norm(curve.evaluate(u) - points[j])),
            bounds=(lo, hi),
            method="bounded",
            options={"xatol": 1e-12},
        )
        best = min(best, res.fun, d[i, j])
    return float(best)


def reference_op(curve, scenario) -> float:
    """Eq. 7 with chord normalisation, from the numpy reference metrics (not opah's)."""
    m = ReferenceCurve(curve.control_points, curve.shape).metrics()
    D = np.linalg.norm(scenario.goal - scenario.start)
    terms = [
        m["jerk_energy"] / D**2,
        m["curvature_energy"] * D**2,
        m["distance_objective"] / D,
        m["length"] / D,
    ]
    return float(np.dot(scenario.weights, terms))


def test_example1_plans_ok_and_the_choice_checks_out(example1):
    r = example1
    sc = r.scenario
    assert r.status == "ok" and r.reason is None
    best = r.best
    pts = sc.waypoints
    # Clearance by brute force, independently of the certified check.
    assert brute_force_clearance(best, pts) >= sc.margin
    assert brute_force_clearance(r.pair.other, pts) >= sc.margin
    # OP recomputed from the curve with the numpy reference.
    op_best = min(r.pair.op, r.pair.partner_op)
    assert reference_op(best, sc) == pytest.approx(op_best, rel=1e-6)
    # No worse than the CBC of its polygon (Tables II/IV/VI).
    k = r.pair.polygon
    cbc = opah.Curve.classical(r.scenario.polygons()[k])
    assert op_best <= reference_op(cbc, sc)
    assert r.cbc["op"][k] == pytest.approx(reference_op(cbc, sc), rel=1e-6)
    # The chosen pair is the least OP_sum among pair candidates, and the best member wins.
    c = r.candidates
    cand = c["is_candidate"]
    assert r.pair.op_sum == pytest.approx(c["op_sum"][cand].min(), rel=1e-12)
    assert c["cluster"][cand][0] == c["partner_cluster"][cand][0]
    assert np.all(np.diff(c["op_sum"]) >= 0)
    assert r.linkage.shape == (2 * len(c["op_sum"]) - 1, 4)


def test_every_kept_pair_is_valid_and_ranked(example1):
    c = example1.candidates
    sc = example1.scenario
    assert np.all(c["clearance"] >= sc.margin) and np.all(c["partner_clearance"] >= sc.margin)
    # OP_sum of a few rows against single-curve evaluation.
    for i in (0, 5, 17):
        p = example1.scenario.polygons()[c["polygon"][i]]
        a = example1.op(opah.Curve(p, c["shape"][i], domain="any"))
        b = example1.op(opah.Curve(p, c["partner_shape"][i], domain="any"))
        assert a + b == pytest.approx(c["op_sum"][i], rel=1e-7)


def documented_draws(sc, polygon: int, seed: int) -> np.ndarray:
    """(2S, 3): λ of pairs 0..S−1, then λ*, re-drawn from the stream's documentation
    (opah.engine.stream) with numpy alone: block b of polygon k has its own
    PCG64(SeedSequence(seed, spawn_key=(k, b))), six uniforms per pair."""
    from opah.engine.stream import BLOCK_SIZE

    lo, hi = np.array(sc.shape_box.low), np.array(sc.shape_box.high)
    u = []
    for b in range(-(-sc.samples // BLOCK_SIZE)):
        n = min(BLOCK_SIZE, sc.samples - b * BLOCK_SIZE)
        gen = np.random.Generator(
            np.random.PCG64(np.random.SeedSequence(seed, spawn_key=(polygon, b)))
        )
        u.append(gen.random((n, 6)))
    u = np.concatenate(u)
    lam = np.clip(
        lo + np.concatenate([u[:, :3], u[:, 3:]]) * (hi - lo),
        np.nextafter(lo, hi),
        np.nextafter(hi, lo),
    )
    return lam


def test_counts_match_an_independent_validity_check(example1):
    sc = example1.scenario
    polys = example1.scenario.polygons()
    # Re-draw polygon 1's samples (some of them invalid) and check validity independently.
    shapes = documented_draws(sc, 0, 1)
    valid = opah.check_obstacles(polys[0], shapes, sc.obstacles, sc.margin, domain="any")
    assert 0 < valid.sum() < len(valid)
    assert example1.counts["valid_curves"][0] == valid.sum()
    both = valid[: sc.samples] & valid[sc.samples :]
    assert example1.counts["valid_pairs"][0] == both.sum()


def test_json_round_trip(example1, tmp_path):
    path = tmp_path / "result.json"
    example1.to_json(path)
    back = opah.PlanResult.from_json(path)
    assert back.status == "ok"
    assert back.best == example1.best
    np.testing.assert_array_equal(back.candidates["op_sum"], example1.candidates["op_sum"])
    np.testing.assert_array_equal(back.linkage, example1.linkage)
    assert back.scenario.to_dict() == example1.scenario.to_dict()
    df = example1.candidates.to_pandas()
    assert len(df) == len(example1.candidates["op_sum"]) and "shape_1" in df


def _plan_json_in_subprocess(threads: int, seed: int) -> dict:
    # Without the work counts: how many pairs got metrics depends on when the best-K
    # threshold reached each block (docs/determinism.md), the result does not.
    code = (
        "import opah, json, sys; r = opah.plan(opah.examples.paper(1), samples=800, seed=%d); "
        "d = r.to_dict(); d.pop('timings'); d['settings'].pop('evaluated_pairs'); "
        "print(json.dumps(d))".replace("%d", str(seed))
    )
    env = dict(os.environ, RAYON_NUM_THREADS=str(threads))
    out = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
    )
    return json.loads(out.stdout)


def test_same_seed_same_result_whatever_the_threads():
    a = _plan_json_in_subprocess(1, 5)
    b = _plan_json_in_subprocess(2, 5)
    assert a == b
    c = _plan_json_in_subprocess(2, 6)
    assert c["candidates"]["shape"] != a["candidates"]["shape"]


def test_infeasible_scenario_is_a_result_not_a_crash():
    sc = paper(1)
    mid = 0.5 * (sc.start + sc.goal)
    # A ball around the straight path, its surface 0.2 from the start: every curve leaves
    # the start inside the margin, so no candidate can be valid.
    wall = Sphere(mid, sc.chord / 2 - 0.2)
    sc = sc.replace(obstacles=[*sc.obstacles, wall])
    r = opah.plan(sc, samples=200)
    assert r.status == "infeasible" and r.best is None
    assert "obstacle 20 (sphere)" in r.reason
    assert r.counts["valid_pairs"].sum() == 0


def test_refinement_improves_or_keeps_the_sample(example1):
    r = opah.plan(paper(1), samples=400, seed=2, refine=True)
    ref = r.refinement
    assert ref["op"] <= ref["sample_op"]
    assert ref["clearance"] >= r.scenario.margin
    if ref["improved"]:
        assert r.best.shape == tuple(ref["shape"])
        assert r.is_clear(r.best)


def test_progress_is_reported():
    calls = []
    opah.plan(paper(2), samples=500, progress=lambda d, t: calls.append((d, t)))
    assert calls == [(k, 10) for k in range(1, 11)]
    # Blocks too small for λ-cells run in batches: progress comes per batch, up to the total.
    calls.clear()
    opah.plan(paper(2), samples=50, progress=lambda d, t: calls.append((d, t)))
    done = [d for d, _ in calls]
    assert done == sorted(set(done)) and calls[-1] == (10, 10)


def test_surfaces_from_a_plan(example1):
    s = example1.surface()
    assert not s.is_developable()
    d = example1.developable_surface(samples=16)
    assert d is not None and d.is_developable()
    assert example1.is_clear(d.curve_b)


def test_op_lower_bound_is_below_op():
    from opah.engine.bound import op_lower_bound as _op_lower_bound
    from opah.objectives import op_value

    sc = paper(1)
    s = opah.sample_shapes(2000, seed=4)
    D = sc.chord
    scale = np.array([D**-2, D**2, 1 / D, 1 / D])
    for p in sc.polygons()[:4]:
        lb = _op_lower_bound(p, s, sc.weights, scale)
        op = op_value(opah.batch_metrics(p, s, domain="any"), sc.weights, D)
        assert np.all(lb <= op)
        assert np.median(lb / op) > 0.5  # and not vacuous: jerk dominates OP here


def test_bound_jerk_is_the_metrics_own():
    """The screening bound's O_J is the core's closed form: bit for bit the metrics' jerk."""
    from opah import _core

    p = paper(1).polygons()[3]
    s = opah.sample_shapes(500, seed=2)
    m = opah.batch_metrics(p, s, domain="any")
    np.testing.assert_array_equal(_core.batch_jerk_energy(p, s, "any"), m["jerk_energy"])
    bad = s.copy()
    bad[7, 1] = np.nan
    with pytest.raises(opah.NonFiniteError, match=r"shapes.*7"):
        _core.batch_jerk_energy(p, bad, "any")
    with pytest.raises(opah.DomainError, match=r"shapes.*0"):
        _core.batch_jerk_energy(p, s + 5.0, "paper")


def test_pruned_ranking_equals_evaluating_every_pair():
    """The bound-ordered evaluation keeps exactly the best K pairs of the full ranking."""
    from opah.objectives import op_value

    sc = paper(2)
    r = opah.plan(sc, samples=3000, seed=3, keep=40)
    assert r.settings["evaluated_pairs"] < int(r.counts["valid_pairs"].sum())
    polys = sc.polygons()
    rows = []
    for k, p in enumerate(polys):
        sh = documented_draws(sc.replace(samples=3000), k, 3)
        ok = opah.check_obstacles(p, sh, sc.obstacles, sc.margin, domain="any")
        both = np.flatnonzero(ok[:3000] & ok[3000:])
        a = op_value(opah.batch_metrics(p, sh[both], domain="any"), sc.weights, sc.chord)
        b = op_value(opah.batch_metrics(p, sh[3000 + both], domain="any"), sc.weights, sc.chord)
        rows += [(a[i] + b[i], k, int(both[i])) for i in range(len(both))]
    rows.sort(key=lambda x: x[0])
    best = rows[:40]
    np.testing.assert_array_equal(r.candidates["polygon"], [k for _, k, _ in best])
    np.testing.assert_array_equal(r.candidates["sample"], [i for *_, i in best])
    np.testing.assert_allclose(r.candidates["op_sum"], [v for v, *_ in best], rtol=1e-14)


def test_joint_trajectories_of_the_pair(example1):
    from opah.robot import gen3, placement_for

    best, partner = example1.joint_trajectory(n_points=80)
    robot = gen3()
    place = placement_for(example1.scenario)
    for traj, curve in ((best, example1.best), (partner, example1.pair.other)):
        assert np.all(np.abs(traj.qd) <= robot.max_velocity + 1e-9)
        assert np.all(np.abs(traj.qdd) <= robot.max_acceleration + 1e-9)
        # The motion starts and ends on the curve's ends, mapped into the base frame.
        ends = robot.fk(np.array([traj.q[0], traj.q[-1]]))[:, :3, 3]
        np.testing.assert_allclose(
            ends, place.apply(curve.evaluate(np.array([0.0, 1.0]))), atol=1e-6
        )
