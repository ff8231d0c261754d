"""Time laws: trapezoidal segments (trapveltraj-like) and TOPP-RA, and path_motion."""

import json

import numpy as np
import pytest

import opah
from opah import Curve
from opah.paper import datafiles as paper_data
from opah.paper import paper_placement
from opah.robot import (
    gen3,
    jerk_limited,
    path_motion,
    time_optimal,
    trapezoidal,
)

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


def trapveltraj_time(d, v, a, f):
    """Segment time of a trapveltraj-shaped profile (acceleration time f·T) for one joint:
    distance d = v_peak (1 - f) T and v_peak = a_used f T, so the velocity limit needs
    T ≥ d / (v (1 - f)) and the acceleration limit T ≥ sqrt(d / (a f (1 - f)))."""
    d = abs(d)
    return max(d / (v * (1 - f)), np.sqrt(d / (a * f * (1 - f))))


@pytest.mark.parametrize("f", [1 / 3, 0.2, 0.5])
def test_trapezoid_is_three_phase_like_trapveltraj(f):
    q = np.array([np.zeros(7), [0.5, -1.0, 1.5, 0.3, -0.2, 0.8, 1.0]])
    d = q[1] - q[0]
    tr = trapezoidal(q, VMAX, AMAX, accel_fraction=f, n_samples=3001)
    T = max(trapveltraj_time(d[j], VMAX[j], AMAX[j], f) for j in range(7))
    assert tr.duration == pytest.approx(T, rel=1e-12)
    assert len(tr) == 3001 and (np.diff(tr.t) > 0).all()
    t, qd, qdd = tr.t, tr.qd, tr.qdd
    v_peak = d / ((1 - f) * T)  # the cruise rate of every joint (area under qd = d)
    acc = t < f * T - 1e-9
    cru = (t > f * T + 1e-9) & (t < (1 - f) * T - 1e-9)
    dec = (t > (1 - f) * T + 1e-9) & (t < T)  # the last sample is at rest (qdd = 0)
    np.testing.assert_allclose(qdd[acc], np.broadcast_to(v_peak / (f * T), qdd[acc].shape))
    np.testing.assert_allclose(qdd[dec], np.broadcast_to(-v_peak / (f * T), qdd[dec].shape))
    if f < 0.5:
        np.testing.assert_allclose(qd[cru], np.broadcast_to(v_peak, qd[cru].shape), rtol=1e-12)
        np.testing.assert_array_equal(qdd[cru], 0.0)
        # A third (f) of the time accelerating, as long decelerating.
        assert acc.mean() == pytest.approx(f, abs=2e-3) and dec.mean() == pytest.approx(f, abs=2e-3)
    # Limits hold, and the slowest joint reaches one of them.
    ratio = max((np.abs(qd).max(0) / VMAX).max(), (np.abs(qdd).max(0) / AMAX).max())
    assert ratio == pytest.approx(1.0, rel=1e-9) and ratio <= 1 + 1e-12
    np.testing.assert_allclose(tr.q[[0, -1]], q, atol=1e-12)


def test_trapezoid_limits_continuity_and_waypoints(waypoints):
    tr = trapezoidal(waypoints, VMAX, AMAX, dt=1e-3)
    t, q, qd, qdd = tr.t, tr.q, tr.qd, tr.qdd
    assert tr.law == "trapezoidal" and q.shape == (len(t), 7)
    # 1 ms steps exactly (the law is stretched to end on a step), strictly increasing.
    np.testing.assert_allclose(np.diff(t), 1e-3, rtol=1e-9)
    assert t[0] == 0 and tr.info["time_scale"] >= 1 and tr.info["time_scale"] < 1 + 1e-3
    assert t[-1] == pytest.approx(tr.waypoint_times[-1], rel=1e-12)
    # Waypoints reached together, at rest: the nearest sample is within one step's motion.
    wi = np.abs(t[:, None] - tr.waypoint_times[None]).argmin(axis=0)
    gap = np.abs(t[wi] - tr.waypoint_times)[:, None]
    assert (np.abs(q[wi] - waypoints) <= VMAX * gap + 1e-12).all()
    assert (np.abs(qd[wi]) <= AMAX * gap + 1e-12).all()
    assert (np.abs(qd) <= VMAX + 1e-12).all()
    assert (np.abs(qdd) <= AMAX + 1e-12).all()
    dt = np.diff(t)[:, None]
    # qd is the derivative of q: the trapezoid rule of qd reproduces q to O(dt² qddd) — qd is
    # piecewise linear, so only the steps across a phase switch contribute (≤ a dt²/4 each).
    q_int = waypoints[0] + np.vstack(
        [np.zeros(7), np.cumsum(0.5 * (qd[1:] + qd[:-1]) * dt, axis=0)]
    )
    np.testing.assert_allclose(q_int, q, atol=3 * len(waypoints) * 8.6 * 1e-6)
    for i in range(len(waypoints) - 1):
        T = tr.waypoint_times[i + 1] - tr.waypoint_times[i]
        d = waypoints[i + 1] - waypoints[i]
        want = max(trapveltraj_time(d[j], VMAX[j], AMAX[j], 1 / 3) for j in range(7))
        assert T == pytest.approx(want * tr.info["time_scale"], rel=1e-12)
        # Never faster than the fastest single-joint profile.
        assert T >= max(single_joint_time(d[j], VMAX[j], AMAX[j]) for j in range(7))


@pytest.mark.parametrize("n", [2, 3, 50, 1000, 1001])
def test_trapezoid_n_samples_exact_and_increasing(waypoints, n):
    tr = trapezoidal(waypoints, VMAX, AMAX, n_samples=n)
    assert len(tr) == n and (np.diff(tr.t) > 0).all()
    assert (np.diff(tr.t) > 0.5 * tr.duration / (n - 1)).all()  # no near-duplicate stamps


def test_trapezoid_single_joint_is_the_textbook_profile():
    # With the acceleration fraction of the fastest profile, the shape-constrained trapezoid
    # is the textbook minimum-time one: T = d/v + v/a (cruise), 2 sqrt(d/a) (triangle).
    q = np.zeros((2, 7))
    q[1, 2] = 2.0
    T = single_joint_time(2.0, 1.3963, 8.6)
    tr = trapezoidal(q, VMAX, AMAX, accel_fraction=(1.3963 / 8.6) / T)
    assert tr.duration == pytest.approx(T, rel=1e-12)
    q[1, 2] = 0.1
    tr = trapezoidal(q, VMAX, AMAX, accel_fraction=0.5)
    assert tr.duration == pytest.approx(2 * np.sqrt(0.1 / 8.6), rel=1e-12)


def test_jerk_limited_matches_the_trapezoid_on_a_straight_path():
    pytest.importorskip("ruckig")
    q = np.zeros((2, 7))
    q[1, 2] = 2.0
    T = single_joint_time(2.0, 1.3963, 8.6)
    f = (1.3963 / 8.6) / T
    rk = jerk_limited(q, VMAX, AMAX, 1e7, n_samples=2001)
    tr = trapezoidal(q, VMAX, AMAX, accel_fraction=f, n_samples=2001)
    # Unbounded jerk: Ruckig's time-optimal profile is the textbook trapezoid.
    assert rk.duration == pytest.approx(T, rel=1e-6)
    np.testing.assert_allclose(rk.q, tr.q, atol=1e-5)
    np.testing.assert_allclose(rk.qd, tr.qd, atol=1e-3)


def test_jerk_limited_keeps_limits_and_the_straight_joint_path(waypoints):
    pytest.importorskip("ruckig")
    jmax = 50.0
    rk = jerk_limited(waypoints, VMAX, AMAX, jmax, dt=1e-3)
    assert rk.law == "jerk_limited" and (np.diff(rk.t) > 0).all()
    assert (np.abs(rk.qd) <= VMAX * (1 + 1e-9)).all()
    assert (np.abs(rk.qdd) <= AMAX * (1 + 1e-9)).all()
    jerk = np.diff(rk.qdd, axis=0) / np.diff(rk.t)[:, None]
    assert np.abs(jerk).max() <= jmax * (1 + 1e-6)
    # Bounded jerk makes it slower than the shape-free trapezoid of the same limits.
    for i in range(len(waypoints) - 1):
        T = rk.waypoint_times[i + 1] - rk.waypoint_times[i]
        d = waypoints[i + 1] - waypoints[i]
        assert T >= max(single_joint_time(d[j], VMAX[j], AMAX[j]) for j in range(7))
        seg = (rk.t >= rk.waypoint_times[i]) & (rk.t <= rk.waypoint_times[i + 1])
        # Phase synchronisation: every sample is on the straight segment between waypoints.
        u = (rk.q[seg] - waypoints[i]) @ d / (d @ d)
        off = rk.q[seg] - waypoints[i] - u[:, None] * d
        assert np.abs(off).max() < 1e-9


def test_trapezoid_arguments():
    with pytest.raises(opah.ArrayShapeError, match="q_waypoints"):
        trapezoidal(np.zeros((1, 7)), 1.0, 1.0)
    with pytest.raises(opah.OpahError, match="max_velocity"):
        trapezoidal(np.eye(7)[:2], -1.0, 1.0)
    with pytest.raises(opah.OpahError, match="equal"):
        trapezoidal(np.zeros((3, 7)), 1.0, 1.0)
    with pytest.raises(opah.OpahError, match="accel_fraction"):
        trapezoidal(np.eye(7)[:2], 1.0, 1.0, accel_fraction=0.6)
    with pytest.raises(opah.OpahError, match="n_samples"):
        trapezoidal(np.eye(7)[:2], 1.0, 1.0, n_samples=1)
    tr = trapezoidal(np.eye(7)[:2], robot=gen3())  # limits from the robot
    assert tr.joint_names[0] == "joint_1"
    assert (np.abs(tr.qd) <= gen3().max_velocity + 1e-12).all()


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
    # Along a straight joint-space line both laws solve the same problem when the trapezoid
    # may choose its acceleration time: equal durations up to TOPP-RA's grid (≲ 1%).
    q = np.array([np.zeros(7), [0.5, -1.0, 1.5, 0.3, -0.2, 0.8, 1.0]])
    d = np.abs(q[1])
    v, a = np.min(VMAX / d), np.min(AMAX / d)  # the path parameter's limits
    T = single_joint_time(1.0, v, a)
    tr = trapezoidal(q, VMAX, AMAX, accel_fraction=min(0.5, (v / a) / T))
    assert tr.duration == pytest.approx(T, rel=1e-12)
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
    e = paper_data.examples()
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
    # TOPP-RA follows the interpolant of all 60 IK points: the tool stays on the curve to its
    # interpolation error (points ~3 mm apart).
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


@pytest.mark.parametrize("law", ["trapezoidal", "jerk_limited", "time_optimal"])
@pytest.mark.parametrize("sampling", [{"n_samples": 777}, {"dt": 1e-3}])
def test_every_law_ends_at_rest_with_peaks_within_the_limits(law, sampling):
    if law == "jerk_limited":
        pytest.importorskip("ruckig")
    robot = gen3()
    q = robot.home + np.array(
        [
            [0, 0, 0, 0, 0, 0, 0],
            [0.4, -0.3, 0.5, 0.6, -0.2, 0.3, 0.8],
            [0.9, 0.1, 0.2, 0.2, 0.4, -0.3, 0.0],
        ]
    )
    fn = {"trapezoidal": trapezoidal, "jerk_limited": jerk_limited, "time_optimal": time_optimal}
    tr = fn[law](q, robot=robot, **sampling)
    assert not tr.qd[-1].any() and not tr.qdd[-1].any()
    if law != "jerk_limited":  # Ruckig's own rounding is not ours to trim
        # Compared as stored: not one ulp over (the limits Kinova's files give).
        assert (np.abs(tr.qd) <= robot.max_velocity).all()
        assert (np.abs(tr.qdd) <= robot.max_acceleration).all()


def test_time_optimal_stays_between_waypoints_on_a_limit():
    """A joint path held on a limit for a stretch (as IK clamps it): the cubic spline through
    the points rings past the limit, the time-optimal motion stays within the waypoints' range,
    within the velocity and acceleration limits, and ends at rest."""
    from scipy.interpolate import CubicSpline

    s = np.linspace(0.0, 1.0, 40)
    q = np.column_stack([np.minimum(1.5 * np.sin(3 * s), 1.2), 0.5 * s, -np.cos(2 * s)])
    ss = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(q, axis=0), axis=1))])
    ss /= ss[-1]
    ring = CubicSpline(ss, q, bc_type="clamped")(np.linspace(0.0, 1.0, 20001))
    assert ring[:, 0].max() > 1.2 + 1e-4  # the premise: a cubic spline overshoots
    v, a = np.array([1.0, 0.8, 1.2]), np.array([2.0, 3.0, 2.5])
    to = time_optimal(q, max_velocity=v, max_acceleration=a, dt=1e-3)
    assert (to.q >= q.min(axis=0)).all() and (to.q <= q.max(axis=0)).all()
    assert to.q[:, 0].max() == 1.2  # reached, not passed
    assert (np.abs(to.qd) <= v).all() and (np.abs(to.qdd) <= a).all()
    assert not to.qd[-1].any() and not to.qdd[-1].any()
    assert max((np.abs(to.qd) / v).max(), (np.abs(to.qdd) / a).max()) > 0.97
    # q̇ is the derivative of q: a finite difference of the samples agrees (1 ms steps).
    np.testing.assert_allclose(np.gradient(to.q, to.t, axis=0)[1:-1], to.qd[1:-1], atol=5e-3)
