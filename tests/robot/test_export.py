"""Exports of joint trajectories: CSV, ROS 2 JointTrajectory YAML, Kortex pre-computed JSON.

Each is read back with the library a user would use (numpy, PyYAML, json) and checked against
the trajectory; each Kortex hard limit (Kinova's documentation) is broken once on purpose.
"""

import json
import math

import numpy as np
import pytest

from opah.robot import gen3, trapezoidal
from opah.robot.export import (
    KORTEX_LIMITS,
    ExportError,
    check_kortex,
    to_csv,
    to_kortex,
    to_ros2_yaml,
)

yaml = pytest.importorskip("yaml")
DEG = math.pi / 180


@pytest.fixture(scope="module")
def robot():
    return gen3()


def slow_move(robot, dq_deg=(5, -3, 4, 2, 0, 1, -2), **kw):
    """A move within Kortex's limits (50 °/s, 1 °/s²), sampled every 1 ms."""
    q0 = robot.home
    q = np.array([q0, q0 + np.radians(dq_deg)])
    opts = dict(max_velocity=50 * DEG, max_acceleration=1 * DEG, robot=robot, dt=1e-3)
    opts.update(kw)
    return trapezoidal(q, **opts)


def test_ros2_yaml_reads_back(tmp_path, robot):
    tr = trapezoidal(np.array([robot.home, robot.home + 0.3]), robot=robot, n_samples=40)
    path = tmp_path / "traj.yaml"
    text = to_ros2_yaml(tr, path, robot=robot, frame_id="base_link")
    assert path.read_text() == text
    msg = yaml.safe_load(path.read_text())
    assert msg["joint_names"] == robot.joint_names
    assert msg["header"]["frame_id"] == "base_link"
    pts = msg["points"]
    assert len(pts) == 40
    for k in (0, 1, 17, 39):
        p = pts[k]
        # PyYAML must read numbers, not strings: exact round trip of every float.
        assert p["positions"] == tr.q[k].tolist()
        assert p["velocities"] == tr.qd[k].tolist()
        assert p["accelerations"] == tr.qdd[k].tolist()
        assert p["effort"] == []
        tfs = p["time_from_start"]
        assert 0 <= tfs["nanosec"] < 10**9 and isinstance(tfs["sec"], int)
        assert tfs["sec"] + 1e-9 * tfs["nanosec"] == pytest.approx(tr.t[k], abs=1e-9)


def test_ros2_rejects_times_equal_to_the_nanosecond(robot):
    tr = trapezoidal(np.array([robot.home, robot.home + 0.3]), robot=robot, n_samples=10)
    t = tr.t.copy()
    t[5] = t[4] + 1e-11
    bad = type(tr)(t=t, q=tr.q, qd=tr.qd, qdd=tr.qdd, joint_names=tr.joint_names, law=tr.law)
    with pytest.raises(ExportError, match="nanosecond"):
        to_ros2_yaml(bad)


def test_kortex_json_reads_back(tmp_path, robot):
    tr = slow_move(robot)
    path = tmp_path / "traj.json"
    to_kortex(tr, path, robot=robot)
    msg = json.loads(path.read_text())
    assert msg["mode"] == "TRAJECTORY_CONTINUITY_MODE_POSITION"
    el = msg["trajectory_elements"]
    assert len(el) == len(tr) <= KORTEX_LIMITS.max_points
    t = np.array([e["time_from_start"] for e in el])
    assert t[0] == 0.0
    np.testing.assert_allclose(np.diff(t), 1e-3, rtol=1e-9)
    ang = np.array([e["joint_angles"] for e in el])
    np.testing.assert_allclose(ang, np.degrees(tr.q), rtol=1e-15)
    spd = np.array([e["joint_speeds"] for e in el])
    assert np.abs(spd).max() <= 50 * (1 + 1e-9)
    acc = np.array([e["joint_accelerations"] for e in el])
    assert np.abs(acc).max() <= 1 * (1 + 1e-9)
    np.testing.assert_allclose(acc, np.degrees(tr.qdd), rtol=1e-15)


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda r: slow_move(r, max_velocity=1.0, max_acceleration=1.0), "acceleration limit"),
        (
            lambda r: slow_move(
                r, (60, 0, 0, 0, 0, 0, 0), max_velocity=1.0, max_acceleration=100.0
            ),
            "velocity limit",
        ),
        (lambda r: slow_move(r, dt=None, n_samples=500), "time stamp 1 is"),
        (lambda r: slow_move(r, (250, 0, 0, 0, 0, 0, 0)), "at most 30"),
    ],
)
def test_kortex_names_the_broken_limit(tmp_path, robot, make, match):
    tr = make(robot)
    path = tmp_path / "bad.json"
    with pytest.raises(ExportError, match=match):
        to_kortex(tr, path, robot=robot)
    assert not path.exists() and not list(tmp_path.iterdir())  # nothing written, no temp


def test_kortex_position_limit_and_continuity(robot):
    q = np.array([robot.home, robot.home])
    q[1, 1] = robot.upper[1] + 0.01  # joint 2 past its limit
    tr = trapezoidal(q, 50 * DEG, 1 * DEG, dt=1e-3, robot=robot)
    with pytest.raises(ExportError, match="position limit of joint_2"):
        check_kortex(tr, robot)
    tr = slow_move(robot)
    q = tr.q.copy()
    q[100:, 0] += 0.01  # a 0.57° jump in 1 ms
    jump = type(tr)(t=tr.t, q=q, qd=tr.qd, qdd=tr.qdd, joint_names=tr.joint_names, law="x")
    with pytest.raises(ExportError, match="position continuity"):
        check_kortex(jump, robot)


def test_csv_reads_back(tmp_path, robot):
    tr = trapezoidal(np.array([robot.home, robot.home + 0.3]), robot=robot, n_samples=25)
    path = tmp_path / "t.csv"
    to_csv(tr, path, robot=robot)
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    np.testing.assert_array_equal(data[:, 0], tr.t)
    np.testing.assert_array_equal(data[:, 8:15], tr.qd)
