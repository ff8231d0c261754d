"""Certified clearance against brute force written here (dense sampling + local refinement).

The brute force evaluates the curve through numpy's Bernstein form (independent of opah's
power form) and refines the best samples with scipy's bounded scalar minimiser. Its value is
an attained distance, so it is ≥ the true minimum; with 20001 samples and refinement to
xatol = 1e-12 it is within ~1e-12 of it on these smooth distance functions.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize_scalar
from scipy.spatial import cKDTree

import opah
from opah.paper import datafiles as paper_data
from opah.scene import Box, Capsule, ConvexHull, Point, PointCloud, Scene, Sphere

RNG_SEED = 20221
# A fixed stream per obstacle kind (str hashes change from process to process).
KIND_SEED = {"point": 0, "sphere": 1, "box": 2}


def bezier_points(cp, lam, t):
    """r(t) from the basis of paper Eq. 1, written out independently of opah."""
    t = np.asarray(t, dtype=np.float64)[:, None]
    l1, l2, l3 = lam
    b0 = (1 - t) ** 3 * (1 - l1 * t)
    b1 = 3 * (1 - t) ** 2 * t * (1 + l1 / 3 * (1 - t) - l2 / 2 * t)
    b2 = 3 * (1 - t) * t**2 * (1 + l2 / 2 * (1 - t) - l3 / 3 * t)
    b3 = t**3 * (1 + l3 * (1 - t))
    cp = np.asarray(cp, dtype=np.float64)
    return b0 * cp[0] + b1 * cp[1] + b2 * cp[2] + b3 * cp[3]


def dist_point(p, q):
    return np.linalg.norm(q - p, axis=-1)


def dist_sphere(c, r, q):
    return np.maximum(np.linalg.norm(q - c, axis=-1) - r, 0.0)


def dist_box(c, h, rot, q):
    local = (q - c) @ rot  # rows: Rᵀ (q - c)
    d = np.abs(local) - h
    return np.linalg.norm(np.maximum(d, 0.0), axis=-1)


def dist_segment(a, b, r, q):
    ab = b - a
    u = np.clip(((q - a) @ ab) / (ab @ ab), 0.0, 1.0)
    return np.maximum(np.linalg.norm(q - (a + u[:, None] * ab), axis=-1) - r, 0.0)


def brute_min(f, n=20001):
    """min over t in [0, 1] of f(t) (f vectorised): dense samples + refinement of the 5 best."""
    ts = np.linspace(0.0, 1.0, n)
    vals = f(ts)
    best = float(vals.min())
    for i in np.argsort(vals)[:5]:
        lo, hi = ts[max(i - 1, 0)], ts[min(i + 1, n - 1)]
        res = minimize_scalar(
            lambda x: float(f(np.array([x]))[0]),
            bounds=(lo, hi),
            method="bounded",
            options={"xatol": 1e-12},
        )
        best = min(best, float(res.fun))
    return best


def random_polygon(rng):
    cp = rng.uniform(0, 10, size=(4, 3))
    cp[3] = cp[0] + rng.uniform(3, 10, size=3)
    return cp


def random_shape(rng):
    return (rng.uniform(-2, 1), rng.uniform(-1, 2), rng.uniform(-1, 2.99))


def scene_and_brute(rng, kind):
    """A random scene of one kind and its numpy distance function."""
    if kind == "point":
        pts = rng.uniform(0, 12, size=(6, 3))
        return Scene([Point(p) for p in pts]), lambda q: np.min(
            [dist_point(p, q) for p in pts], axis=0
        )
    if kind == "sphere":
        cs = rng.uniform(0, 12, size=(4, 3))
        rs = rng.uniform(0.2, 2.0, size=4)
        return Scene([Sphere(c, r) for c, r in zip(cs, rs, strict=True)]), lambda q: np.min(
            [dist_sphere(c, r, q) for c, r in zip(cs, rs, strict=True)], axis=0
        )
    # Oriented boxes from random quaternions.
    boxes = []
    for _ in range(3):
        quat = rng.normal(size=4)
        boxes.append(Box(rng.uniform(0, 12, 3), rng.uniform(0.2, 1.5, 3), quat))
    return Scene(boxes), lambda q: np.min(
        [dist_box(b.center, b.half_extents, b.rotation, q) for b in boxes], axis=0
    )


@pytest.mark.parametrize("kind", ["point", "sphere", "box"])
def test_against_brute_force(kind):
    rng = np.random.default_rng([RNG_SEED, KIND_SEED[kind]])
    for _ in range(25):
        cp = random_polygon(rng)
        lam = random_shape(rng)
        scene, dist = scene_and_brute(rng, kind)
        curve = opah.Curve(cp, lam)
        res = opah.clearance(curve, scene)
        brute = brute_min(lambda t, cp=cp, lam=lam, dist=dist: dist(bezier_points(cp, lam, t)))
        # Never more clearance than the curve has (brute is ≥ the truth), beyond the tolerance.
        assert res.distance <= brute + res.tolerance
        assert res.lower_bound <= brute + 1e-12
        assert res.distance - res.lower_bound <= res.tolerance * (1 + 1e-9)  # rounding of U - tol
        # The reported distance is attained at the reported point (so it is ≥ the truth);
        # boxes: parry's cuboid query vs numpy, agreeing to rounding.
        assert np.allclose(res.point, bezier_points(cp, lam, [res.t])[0], atol=1e-12)
        assert abs(dist(res.point[None, :])[0] - res.distance) <= 1e-9
        # And it agrees with the refined brute force within tolerance plus its error.
        assert abs(res.distance - brute) <= res.tolerance + 1e-9
        ob = scene[res.obstacle_index]
        assert ob is res.obstacle


@pytest.mark.parametrize("kind", ["point", "sphere", "box"])
def test_margin_never_false_clear(kind):
    rng = np.random.default_rng([RNG_SEED, 7, KIND_SEED[kind]])
    for _ in range(6):
        cp = random_polygon(rng)
        scene, dist = scene_and_brute(rng, kind)
        shapes = np.array([random_shape(rng) for _ in range(30)])
        exact = opah.batch_clearance(cp, shapes, scene)
        for margin in (0.3, 1.0, float(np.median(exact))):
            fast = opah.batch_clearance(cp, shapes, scene, margin=margin)
            valid = opah.check_obstacles(cp, shapes, scene, margin=margin)
            assert np.array_equal(valid, fast >= margin)
            for s, lam in enumerate(shapes):
                f = lambda t, lam=lam, d=dist, c=cp: d(bezier_points(c, lam, t))  # noqa: E731
                brute = brute_min(f, n=4001)
                # The brute force and the core evaluate the same curve points in different
                # arithmetic (numpy's basis, the core's power form): the same distance can
                # differ by rounding, seen up to 2.4e-15 where the margin is the clearance
                # many curves share at a common end point. 1e-12 is this file's rounding
                # allowance elsewhere.
                if brute < margin - 1e-12:
                    assert not valid[s]
                if valid[s]:
                    # A certified lower bound: never above the clearance.
                    assert fast[s] <= exact[s] + 1e-12
                else:
                    assert exact[s] <= fast[s] + 1e-7


def arch():
    # A planar symmetric arch; its top is at t = 1/2 for symmetric λ.
    return np.array([[0.0, 0.0, 0.0], [1.0, 2.0, 0.0], [3.0, 2.0, 0.0], [4.0, 0.0, 0.0]])


@pytest.mark.parametrize("eps", [1e-7, -1e-7])
@pytest.mark.parametrize("lam", [(0.0, 0.0, 0.0), (0.7, 0.0, -0.7)])
def test_tangent_sphere_at_margin(eps, lam):
    cp = arch()
    margin, radius = 0.5, 1.0
    # The top of the curve (x = 2 by symmetry; its height refined in numpy).
    top = bezier_points(cp, lam, [0.5])[0]
    assert abs(top[0] - 2.0) < 1e-14
    ys = bezier_points(cp, lam, np.linspace(0, 1, 100001))[:, 1]
    assert ys.max() <= top[1] + 1e-15  # t = 1/2 is the top
    # ||r(t) - c|| ≥ c_y - r_y(t) ≥ c_y - top_y, with equality at the top: exact clearance.
    c = np.array([2.0, top[1] + radius + margin + eps, 0.0])
    scene = Scene([Sphere(c, radius)])
    res = opah.clearance(opah.Curve(cp, lam), scene)
    assert abs(res.distance - (margin + eps)) <= res.tolerance + 1e-14
    assert res.tolerance <= 1e-8  # 1e-9 × the polygon's size (≈ 4.5)
    valid = opah.check_obstacles(cp, np.array([lam]), scene, margin=margin)[0]
    assert valid == (eps > 0)
    v = opah.batch_clearance(cp, np.array([lam]), scene, margin=margin)[0]
    assert (v >= margin) == (eps > 0)
    # With a tool radius the same test shifts by ρ.
    rho = 0.2
    valid = opah.check_obstacles(cp, np.array([lam]), scene, margin=margin - rho, tool_radius=rho)
    assert valid[0] == (eps > 0)


def test_obstacle_at_end_points():
    cp = arch()
    curve = opah.Curve(cp, (0.3, 0.2, -0.1))
    res = opah.clearance(curve, Scene([Point(cp[0])]))
    assert res.distance == 0.0 and res.t == 0.0 and res.obstacle_index == 0
    far = cp[3] + np.array([0.3, -0.4, 0.0])  # beyond the goal, 0.5 away from it
    res = opah.clearance(curve, Scene([Point([50.0, 50.0, 50.0]), Point(far)]))
    brute = brute_min(lambda t: dist_point(far, bezier_points(cp, curve.shape, t)))
    assert abs(res.distance - brute) <= res.tolerance + 1e-12
    assert res.obstacle_index == 1
    assert res.distance <= 0.5 + 1e-15


@pytest.mark.parametrize("l3", [2.999, 2.999999, 2.9999999999])
def test_vanishing_end_speed(l3):
    # λ3 → 3: r'(1) = (3 - λ3)(P3 - P2) → 0, the curve creeps into the goal.
    cp = np.array([[0.0, 0.0, 0.0], [1.0, 3.0, 0.5], [4.0, 3.0, -0.5], [5.0, 0.0, 0.0]])
    lam = (0.2, -0.3, l3)
    rng = np.random.default_rng(5)
    pts = cp[3] + rng.normal(scale=0.6, size=(8, 3))
    scene = Scene.from_points(pts)
    res = opah.clearance(opah.Curve(cp, lam), scene)
    brute = brute_min(
        lambda t: np.min([dist_point(p, bezier_points(cp, lam, t)) for p in pts], axis=0)
    )
    assert res.distance <= brute + res.tolerance
    assert abs(res.distance - brute) <= res.tolerance + 1e-9


def test_tool_radius_and_empty_scene():
    cp = arch()
    curve = opah.Curve(cp)
    a = opah.clearance(curve, [Point([2.0, 3.0, 0.0])])
    b = opah.clearance(curve, [Point([2.0, 3.0, 0.0])], tool_radius=0.25)
    assert b.distance == pytest.approx(a.distance - 0.25, abs=1e-15)
    empty = opah.clearance(curve, Scene([]))
    assert empty.distance == np.inf and empty.obstacle_index is None
    with pytest.raises(opah.OpahError, match="tool_radius"):
        opah.clearance(curve, [Point([0, 0, 1])], tool_radius=-1)
    with pytest.raises(opah.NonFiniteError, match="margin"):
        opah.batch_clearance(cp, np.zeros((1, 3)), [Point([0, 0, 1])], margin=np.nan)
    with pytest.raises(opah.DomainError, match="shapes"):
        opah.batch_clearance(cp, np.array([[0.0, 0.0, 5.0]]), [Point([0, 0, 1])])


def test_capsule_hull_and_cloud():
    rng = np.random.default_rng(11)
    for _ in range(8):
        cp = random_polygon(rng)
        lam = random_shape(rng)
        a, b = rng.uniform(0, 12, 3), rng.uniform(0, 12, 3)
        curve = opah.Curve(cp, lam)
        res = opah.clearance(curve, [Capsule(a, b, 0.7)])
        brute = brute_min(
            lambda t, a=a, b=b, c=cp, sh=lam: dist_segment(a, b, 0.7, bezier_points(c, sh, t))
        )
        assert abs(res.distance - brute) <= res.tolerance + 1e-9
        # A hull of a rotated box's corners is that box.
        box = Box(rng.uniform(0, 12, 3), rng.uniform(0.3, 2, 3), rng.normal(size=4))
        corners = np.array(
            [[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float
        )
        corners = box.center + (corners * box.half_extents) @ box.rotation.T
        h = opah.clearance(curve, [ConvexHull(corners)])
        bx = opah.clearance(curve, [box])
        # GJK on the hull converges to ~1e-10 relative.
        assert abs(h.distance - bx.distance) <= 1e-7
        # A cloud: brute force with a k-d tree.
        pts = rng.uniform(0, 12, size=(3000, 3))
        tree = cKDTree(pts)
        res = opah.clearance(curve, [PointCloud(pts)])
        brute = brute_min(lambda t, k=tree, c=cp, sh=lam: k.query(bezier_points(c, sh, t))[0])
        assert abs(res.distance - brute) <= res.tolerance + 1e-9
        assert res.obstacle_index == 0


def example1():
    data = paper_data.examples()
    ex = data["examples"]["1"]
    return np.array(ex["start"], float), np.array(ex["goal"], float), np.array(ex["rows"], float)


def test_paper_example1_validity():
    start, goal, rows = example1()
    obstacles = rows.reshape(-1, 3)  # all 20 row points
    scene = Scene.from_points(obstacles)
    margin = 0.5
    got, want, gaps = [], [], []
    for k in range(10):
        cp = np.array([start, rows[k][0], rows[k][1], goal])
        valid = bool(opah.check_obstacles(cp, np.zeros((1, 3)), scene, margin=margin)[0])
        brute = brute_min(
            lambda t, cp=cp: np.min(
                [dist_point(p, bezier_points(cp, (0, 0, 0), t)) for p in obstacles], axis=0
            )
        )
        res = opah.clearance(opah.Curve(cp), scene)
        assert abs(res.distance - brute) <= res.tolerance + 1e-9
        got.append(valid)
        want.append(brute >= margin)
        gaps.append(abs(brute - margin))
    # No curve is within 1e-6 of the margin, so the verdicts are not a rounding question.
    assert min(gaps) > 1e-6
    assert got == want
    # Recorded for the report: which r_k clear all 20 obstacles at λ = 0.
    valid_k = [k + 1 for k in range(10) if got[k]]
    assert len(valid_k) == sum(want)


def test_batch_matches_single_and_is_deterministic():
    rng = np.random.default_rng(3)
    cp = random_polygon(rng)
    scene = Scene([Point(p) for p in rng.uniform(0, 12, size=(20, 3))] + [Sphere([5, 5, 5], 1)])
    shapes = np.array([random_shape(rng) for _ in range(500)])
    v = opah.batch_clearance(cp, shapes, scene)
    assert v.shape == (500,) and v.dtype == np.float64
    for s in range(0, 500, 50):
        assert v[s] == opah.clearance(opah.Curve(cp, shapes[s]), scene).distance
    assert np.array_equal(v, opah.batch_clearance(cp, shapes, scene))
    m = opah.batch_clearance(cp, shapes, scene, margin=1.0)
    assert np.array_equal(m, opah.batch_clearance(cp, shapes, scene, margin=1.0))


def test_batch_metrics_with_scene():
    rng = np.random.default_rng(4)
    cp = random_polygon(rng)
    scene = Scene.from_points(rng.uniform(0, 12, size=(20, 3)))
    shapes = np.array([random_shape(rng) for _ in range(200)])
    plain = opah.batch_metrics(cp, shapes)
    assert "clearance" not in plain
    both = opah.batch_metrics(cp, shapes, scene=scene, margin=0.5, tool_radius=0.1)
    for k in plain:
        assert np.array_equal(plain[k], both[k])
    clear = opah.batch_clearance(cp, shapes, scene, tool_radius=0.1, margin=0.5)
    assert np.array_equal(both["clearance"], clear)
    assert np.array_equal(both["valid"], clear >= 0.5)
    nomargin = opah.batch_metrics(cp, shapes, scene=scene)
    assert "valid" not in nomargin
    assert np.array_equal(nomargin["clearance"], opah.batch_clearance(cp, shapes, scene))


def test_same_result_for_any_thread_count():
    import os
    import subprocess
    import sys

    code = (
        "import hashlib, numpy as np, opah\n"
        "rng = np.random.default_rng(8)\n"
        "cp = rng.uniform(0, 10, (4, 3)); cp[3] += 5\n"
        "sc = opah.scene.Scene([opah.scene.PointCloud(rng.uniform(0, 12, (500, 3)))])\n"
        "sh = np.column_stack([rng.uniform(-2, 1, 3000), rng.uniform(-1, 2, 3000),"
        " rng.uniform(-1, 2.9, 3000)])\n"
        "a = opah.batch_clearance(cp, sh, sc); b = opah.batch_clearance(cp, sh, sc, margin=0.3)\n"
        "print(hashlib.sha256(a.tobytes() + b.tobytes()).hexdigest())\n"
    )
    outs = set()
    for n in ("1", "2", "3"):
        env = {**os.environ, "RAYON_NUM_THREADS": n}
        r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        outs.add(r.stdout)
    assert len(outs) == 1
