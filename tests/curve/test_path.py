"""opah.Path: segments joined at via points, G1 everywhere and G2 where claimed, evaluated
over the whole path; checked against the numpy reference curve (opah.reference), which
computes derivatives from the basis polynomials without the core."""

from __future__ import annotations

import json
import pickle

import numpy as np
import pytest

import opah
from opah.curve.path import G1_TOLERANCE, Path
from opah.curve.reference import ReferenceCurve
from opah.planning.fit import fit_route, fit_vias
from opah.robot.joint_path import arc_length_points
from opah.scene.clearance import PathClearance


def _ref_unit_tangent(curve, t):
    d = ReferenceCurve(curve.control_points, curve.shape).derivative([t], 1)[0]
    return d / np.linalg.norm(d)


def _ref_curvature_vector(curve, t):
    ref = ReferenceCurve(curve.control_points, curve.shape)
    d1, d2 = ref.derivative([t], 1)[0], ref.derivative([t], 2)[0]
    s2 = d1 @ d1
    return (d2 - d1 * (d1 @ d2) / s2) / s2


def _check_joins(path: Path, expect_g2: bool | None = None):
    for j, (a, b) in enumerate(zip(path.segments[:-1], path.segments[1:], strict=True)):
        assert np.array_equal(a.control_points[-1], b.control_points[0])
        ta, tb = _ref_unit_tangent(a, 1.0), _ref_unit_tangent(b, 0.0)
        assert np.linalg.norm(ta - tb) <= 1e-9, f"join {j} is not G1"
        gap = np.linalg.norm(_ref_curvature_vector(a, 1.0) - _ref_curvature_vector(b, 0.0))
        if path.continuity[j] == "G2":
            assert gap * path.size <= 1e-9, f"join {j} claims G2, gap {gap}"
        if expect_g2:
            assert path.continuity[j] == "G2"


def _two_segments():
    a = opah.Curve([[0, 0, 0], [1, 0, 0], [2, 1, 0.5], [2, 2, 1.0]], (0.3, -0.4, 0.5))
    # Same tangent direction at (2, 2, 1): P1 − P0 ∥ P3 − P2 of the first segment.
    d = a.control_points[3] - a.control_points[2]
    b = opah.Curve([a.control_points[3], a.control_points[3] + 0.7 * d, [3, 4, 0], [4, 4, 0]])
    return a, b


def test_evaluation_over_the_whole_path():
    a, b = _two_segments()
    p = Path([a, b])
    la, lb = a.length(), b.length()
    np.testing.assert_allclose(p.breaks, [0.0, la / (la + lb), 1.0], rtol=1e-15)
    assert p.length() == pytest.approx(
        ReferenceCurve(a.control_points, a.shape).length()
        + ReferenceCurve(b.control_points, b.shape).length(),
        rel=1e-12,
    )
    u = np.linspace(0, 1, 101)
    idx, t = p.locate(u)
    ref_pts = np.array(
        [
            ReferenceCurve(s.control_points, s.shape).derivative([ti], 0)[0]
            for s, ti in zip([p.segments[i] for i in idx], t, strict=True)
        ]
    )
    np.testing.assert_allclose(p.evaluate(u), ref_pts, atol=1e-12)
    ref_k = [
        ReferenceCurve(p.segments[i].control_points, p.segments[i].shape).curvature([ti])[0]
        for i, ti in zip(idx, t, strict=True)
    ]
    np.testing.assert_allclose(p.curvature(u), ref_k, rtol=1e-10)
    ref_tau = [
        ReferenceCurve(p.segments[i].control_points, p.segments[i].shape).torsion([ti])[0]
        for i, ti in zip(idx, t, strict=True)
    ]
    np.testing.assert_allclose(p.torsion(u), ref_tau, rtol=1e-9, atol=1e-12)
    assert p.evaluate(0.0).tolist() == a.control_points[0].tolist()
    assert p.evaluate(1.0).tolist() == b.control_points[3].tolist()
    m, ma, mb = p.metrics(), a.metrics(), b.metrics()
    for k in ma:
        assert m[k] == pytest.approx(ma[k] + mb[k], rel=1e-14)
    _check_joins(p)
    assert p.continuity == ("G1",)  # an arbitrary G1 join has a curvature jump


def test_one_segment_is_the_curve():
    c = opah.Curve([[0, 0, 0], [1, 2, 0], [3, 2, 1], [4, 0, 0]], (0.5, -0.2, 1.0))
    p = Path([c])
    u = np.linspace(0, 1, 17)
    assert np.array_equal(p.evaluate(u), c.evaluate(u))  # u is t, bit for bit
    assert p.segments == (c,) and p.joins == () and p.length() == c.length()


def test_arc_length_points_of_a_path_are_its_segments_exact_ones():
    a = opah.Curve([[0, 0, 0], [1, 0, 0], [2, 1, 0], [2, 2, 0]])
    b = opah.Curve([[2, 2, 0], [2, 3, 0], [3, 4, 0], [4, 4, 0]], (0.3, 0, -0.2))
    p = Path([a, b])
    u, s = p.arc_length_points(9)
    # The joint path's exact placement of a Path is the same (each segment's own inversion).
    eu, es = arc_length_points(p, 9, exact=True)
    assert np.array_equal(u, eu) and np.array_equal(s, es)
    # Independent: the arc length up to each point, as a dense polyline's (error ~1e-10).
    total = p.length()
    for ui, si in zip(u[1:-1], s[1:-1], strict=True):
        pts = p.evaluate(np.linspace(0.0, ui, 20001))
        done = np.linalg.norm(np.diff(pts, axis=0), axis=1).sum()
        assert done == pytest.approx(si * total, rel=1e-8)
    with pytest.raises(opah.OpahError, match=r"^n_points: at most"):
        p.arc_length_points(10**9)


def test_bad_paths_name_the_segment():
    a, b = _two_segments()
    with pytest.raises(opah.OpahError, match=r"segments\[1\]: starts at"):
        Path([a, opah.Curve(b.control_points + 1e-6)])
    kinked = opah.Curve(
        [b.control_points[0], b.control_points[0] + [0, 0, 1], [3, 4, 0], [4, 4, 0]]
    )
    with pytest.raises(opah.OpahError, match=r"segments\[1\]: the tangents"):
        Path([a, kinked])
    with pytest.raises(opah.OpahError, match="at least one segment"):
        Path([])
    with pytest.raises(opah.OpahError, match=r"u: the path parameter"):
        Path([a]).evaluate(1.5)


def test_g1_tolerance_is_tight():
    a, _ = _two_segments()
    d = a.control_points[3] - a.control_points[2]
    side = np.cross(d, [0.0, 0.0, 1.0])
    side /= np.linalg.norm(side)
    for tilt, ok in ((1e-11, True), (1e-7, False)):
        p1 = a.control_points[3] + d + tilt * np.linalg.norm(d) * side
        b = opah.Curve([a.control_points[3], p1, [3, 4, 0], [4, 4, 0]])
        if ok:
            assert Path([a, b]).joins[0].angle <= G1_TOLERANCE
        else:
            with pytest.raises(opah.OpahError):
                Path([a, b])


def test_route_fit_is_g2_at_every_join():
    # A planar zig-zag route and a 3-D one; the blends meet with zero curvature.
    scene = opah.scene.Scene([opah.scene.Sphere([5.0, 5.0, 5.0], 0.1)])
    for pts in (
        [[0, 0, 0], [1, 1, 0], [2, 0, 0], [3, 1, 0], [4, 0, 0]],
        [[0, 0, 0], [1, 0.5, 0.2], [1.5, 1.5, 1.0], [2.5, 1.0, 2.0], [3, 3, 3]],
    ):
        path = fit_route(np.array(pts, float), scene, 0.05, 0.05)
        # One blend (λ2 = −2) per corner, straight pieces between blends that do not meet.
        assert sum(s.shape[1] == -2.0 for s in path.segments) == len(pts) - 2
        _check_joins(path, expect_g2=True)
        assert path.length() < np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1))


def test_via_fit_is_g2_where_the_legs_clear():
    scene = opah.scene.Scene([opah.scene.Sphere([5.0, 5.0, 5.0], 0.1)])
    pts = np.array([[0, 0, 0], [1, 1, 0.2], [2, 0, 0.5], [3, 1.5, 0.0]], float)
    path = fit_vias(pts, scene, 0.05)
    assert len(path) == 3
    np.testing.assert_array_equal(path.via_points, pts)
    _check_joins(path, expect_g2=True)


def test_clearance_of_a_path_is_per_segment():
    a, b = _two_segments()
    scene = [opah.scene.Sphere([2.5, 2.5, 0.0], 0.3)]
    pc = opah.clearance(Path([a, b]), scene)
    assert isinstance(pc, PathClearance) and len(pc.segments) == 2
    singles = [opah.clearance(s, scene) for s in (a, b)]
    assert pc.distance == min(r.distance for r in singles)
    assert pc.lower_bound == min(r.lower_bound for r in singles)


def test_json_and_pickle_round_trip():
    a, b = _two_segments()
    p = Path([a, b])
    back = Path.from_dict(json.loads(json.dumps(p.to_dict())))
    assert back == p and pickle.loads(pickle.dumps(p)) == p
