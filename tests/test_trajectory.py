"""Time laws: trapezoidal segments (trapveltraj-like) and TOPP-RA, and path_motion."""

import json
from importlib import resources

import numpy as np
import pytest

import opah
from opah import Curve
from opah.robot import gen3, paper_placement, path_motion, time_optimal, trapezoidal

VMAX = np.array([1.3963] * 4 + [1.2218] * 3)
AMAX = np.full(7, 8.6)


def single_joint_time(d, v, a):
    """Textbook minimum time of a rest-to-rest move of length d under |v|, |a| limits."""
    d = abs(d)
    return 2 * np.sqrt(d / a) if d <= v * v / a else d / v + v / a


@pytest.fixture(scope="module")
def waypoints():
    rng = np.random.default_rng(7)
    return np.cumsum(rng.uniform(-0.6, 0.6, size=(6, 7)), axis=0)


def test_trapezoid_limits_continuity_and_waypoints(waypoints):
    tr = trapezoidal(waypoints, VMAX, AMAX, n_samples=4000)
    t, q, qd, qdd = tr.t, tr.q, tr.qd, tr.qdd
    assert tr.law == "trapezoidal" and q.shape == (len(t), 7)
    assert (np.diff(t) > 0).all() and t[0] == 0
    # Waypoints reached together, at rest.
    wi = np.searchsorted(t, tr.waypoint_times)
    np.testing.assert_allclose(t[wi], tr.waypoint_times, atol=0)
    np.testing.assert_allclose(q[wi], waypoints, atol=1e-12)
    np.testing.assert_array_equal(qd[wi], 0.0)
    # Limits (exact by construction; 1e-12 for rounding).
    assert (np.abs(qd) <= VMAX + 1e-12).all()
    assert (np.abs(qdd) <= AMAX + 1e-12).all()
    # Continuity of q and qd: no step larger than the bounded derivative allows.
    dt = np.diff(t)[:, None]
    assert (np.abs(np.diff(q, axis=0)) <= VMAX * dt + 1e-12).all()
    assert (np.abs(np.diff(qd, axis=0)) <= AMAX * dt + 1e-12).all()
    # qd is the derivative of q: trapezoid rule of qd reproduces q (qd is piecewise linear,
    # so the rule is exact up to rounding).
    q_int = waypoints[0] + np.vstack(
        [np.zeros(7), np.cumsum(0.5 * (qd[1:] + qd[:-1]) * dt, axis=0)]
    )
    np.testing.assert_allclose(q_int, q, atol=1e-9)
    # Each segment is no faster than any joint could move alone, and some limit is reached.
    for i in range(len(waypoints) - 1):
        T = tr.waypoint_times[i + 1] - tr.waypoint_times[i]
        d = waypoints[i + 1] - waypoints[i]
        alone = max(single_joint_time(d[j], VMAX[j], AMAX[j]) for j in range(7))
        assert T >= alone - 1e-12
        seg = (t >= tr.waypoint_times[i]) & (t <= tr.waypoint_times[i + 1])
        hit_v = np.isclose(np.abs(qd[seg]).max(axis=0), VMAX, rtol=1e-9).any()
        hit_a = np.isclose(np.abs(qdd[seg]).max(axis=0), AMAX, rtol=1e-9).any()
        assert hit_a and (hit_v or T < alone + 1e-9)


def test_trapezoid_single_joint_is_the_textbook_profile():
    q = np.zeros((2, 7))
    q[1, 2] = 2.0  # cruise reached: 2/1.3963 + 1.3963/8.6
    tr = trapezoidal(q, VMAX, AMAX)
    assert tr.duration == pytest.approx(single_joint_time(2.0, 1.3963, 8.6), rel=1e-12)
    q[1, 2] = 0.1  # triangle
    tr = trapezoidal(q, VMAX, AMAX)
    assert tr.duration == pytest.approx(2 * np.sqrt(0.1 / 8.6), rel=1e-12)


def test_trapezoid_arguments():
    with pytest.raises(opah.ArrayShapeError, match="q_waypoints"):
        trapezoidal(np.zeros((1, 7)), 1.0, 1.0)
    with pytest.raises(opah.OpahError, match="max_velocity"):
        trapezoidal(np.eye(7)[:2], -1.0, 1.0)
    with pytest.raises(opah.OpahError, match="equal"):
        trapezoidal(np.zeros((3, 7)), 1.0, 1.0)
    tr = trapezoidal(np.eye(7)[:2], robot=gen3())  # limits from the robot
    assert tr.joint_names[0] == "joint_1"


def test_time_optimal_within_limits_and_no_slower(waypoints):
    tr = trapezoidal(waypoints, VMAX, AMAX)
    to = time_optimal(waypoints, max_velocity=VMAX, max_acceleration=AMAX, n_samples=3000)
    # 1e-6 slack: TOPP-RA enforces the limits at its grid; the result is rescaled to hold them.
    assert (np.abs(to.qd) <= VMAX + 1e-6).all()
    assert (np.abs(to.qdd) <= AMAX + 1e-6).all()
    np.testing.assert_allclose(to.q[[0, -1]], waypoints[[0, -1]], atol=1e-9)
    np.testing.assert_allclose(to.qd[[0, -1]], 0.0, atol=1e-6)
    assert to.duration <= tr.duration
    # qd is the derivative of q (toppra's own output, checked by finite differences).
    mid = slice(1, -1)
    fd = np.gradient(to.q, to.t, axis=0)
    assert np.abs(fd[mid] - to.qd[mid]).max() < 1e-2 * VMAX.max()


def test_time_optimal_on_one_segment_matches_the_trapezoid():
    # Along a straight joint-space line both laws solve the same problem: equal durations up to
    # TOPP-RA's grid discretisation (≲ 1%).
    q = np.array([np.zeros(7), [0.5, -1.0, 1.5, 0.3, -0.2, 0.8, 1.0]])
    tr = trapezoidal(q, VMAX, AMAX)
    to = time_optimal(q, max_velocity=VMAX, max_acceleration=AMAX, gridpoints=400)
    assert to.duration == pytest.approx(tr.duration, rel=1e-2)


def test_csv_and_dict(tmp_path, waypoints):
    tr = trapezoidal(waypoints, VMAX, AMAX, n_samples=50)
    path = tmp_path / "traj.csv"
    text = tr.to_csv(path)
    assert path.read_text() == text
    header = text.splitlines()[0].split(",")
    assert header[:2] == ["t", "q_joint_1"] and len(header) == 1 + 3 * 7
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    np.testing.assert_array_equal(data[:, 0], tr.t)  # repr() round-trips float64
    np.testing.assert_array_equal(data[:, 1:8], tr.q)
    np.testing.assert_array_equal(data[:, 15:22], tr.qdd)
    d = tr.to_dict()
    assert d["law"] == "trapezoidal" and len(d["q"]) == len(tr)
    json.dumps(d)


@pytest.fixture(scope="module")
def example2_curve():
    e = json.loads(resources.files("opah").joinpath("data", "paper_examples.json").read_text())
    e = e["examples"]["2"]
    cp = np.array([e["start"], *e["rows"][4], e["goal"]], float)
    return Curve(cp, (-0.3504, -0.5651, 1.4121), domain="any")


def test_path_motion_both_laws(example2_curve):
    robot = gen3()
    pl = paper_placement(2)
    tr = path_motion(example2_curve, robot, pl, "trapezoidal", n_points=60, n_waypoints=8)
    to = path_motion(example2_curve, robot, pl, "time_optimal", n_points=60)
    pts = tr.info["points"]
    np.testing.assert_allclose(pts, to.info["points"])
    # Both start and end on the path's ends.
    for traj in (tr, to):
        ends = robot.positions(traj.q[[0, -1]])
        np.testing.assert_allclose(ends, pts[[0, -1]], atol=1e-8)
        assert (np.abs(traj.qd) <= robot.max_velocity + 1e-6).all()
        assert (np.abs(traj.qdd) <= robot.max_acceleration + 1e-6).all()
    # TOPP-RA follows the spline through all 60 IK points: the tool stays on the curve to the
    # spline's interpolation error (points ~3 mm apart).
    dev_to = np.linalg.norm(robot.positions(to.q)[:, None] - pts[None], axis=2).min(axis=1)
    assert dev_to.max() < 2e-3
    assert tr.info["path_deviation"] < 0.02
    assert to.duration <= tr.duration
    with pytest.raises(opah.OpahError, match="time_law"):
        path_motion(example2_curve, robot, pl, "bang-bang")


def test_path_motion_names_the_unreachable_point(example2_curve):
    # Shift the scenario 45 cm along x: the goal end leaves the arm's reach.
    far = opah.robot.Placement("cm", offset=(0.813, -0.072, 0.232))
    with pytest.raises(opah.UnreachableError, match=r"path point \d+ of 50 \(curve t = ") as info:
        path_motion(example2_curve, placement=far, n_points=50)
    i = info.value.index
    assert "out of reach" in str(info.value)
    # The reported point is far from the shoulder (beyond the reach, or the arm is stretched).
    pts = far.apply(example2_curve.evaluate(info.value.t))
    center, radius = gen3().reach
    assert np.linalg.norm(pts - center) > 0.8 * radius
    assert 0 < i < 50
