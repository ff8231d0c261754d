"""``opah motion`` and ``opah report`` of a route (a path of several segments): one joint
motion over every segment, written as a ROS 2 ``trajectory_msgs/JointTrajectory`` that rosbags'
ROS 2 types serialise to CDR and back, and a report page of the route.

References: the TCP from a numpy forward kinematics of the URDF joints
(:func:`opah.curve.reference.end_frame`), and the path itself.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import opah
from opah.curve.reference import end_frame

yaml = pytest.importorskip("yaml")
pytest.importorskip("ompl")


def run(*args):
    return subprocess.run([sys.executable, "-m", "opah.cli", *args], capture_output=True, text=True)


@pytest.fixture(scope="module")
def route(tmp_path_factory, two_legs):
    d = tmp_path_factory.mktemp("route")
    (d / "via.json").write_text(json.dumps(two_legs), encoding="utf-8")
    r = run(
        "plan", str(d / "via.json"), "--arm-clearance", "0", "--tool", "robotiq_2f85",
        "--out", str(d), "--quiet",
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    return d / "result.json"


def _tcp(robot, q):
    return np.array([end_frame(robot.joints, qi)[1] for qi in q])


def test_the_motion_runs_through_every_segment(route, two_legs):
    res = opah.PlanResult.from_json(route)
    path = res.path
    assert len(path) == 2 and res.pair is None
    traj = res.path_trajectory(time_law="time_optimal")
    tcp = _tcp(res.robot(), traj.q)  # the gripper's TCP, by numpy
    np.testing.assert_allclose(tcp[0], two_legs["start"], atol=1e-6)
    np.testing.assert_allclose(tcp[-1], two_legs["goal"], atol=1e-6)
    # Every sample lies on the path (a dense polyline of both segments), and the TCP passes
    # the via point without stopping there: the joins are G1, one motion spans them.
    dense = path.evaluate(np.linspace(0.0, 1.0, 20001))
    off = np.min(np.linalg.norm(tcp[:, None, :] - dense[None, ::4], axis=-1), axis=1)
    assert off.max() < 1e-3
    at_via = int(np.argmin(np.linalg.norm(tcp - two_legs["via"][0], axis=1)))
    assert np.linalg.norm(tcp[at_via] - two_legs["via"][0]) < 2e-3
    assert 0 < at_via < len(tcp) - 1 and np.abs(traj.qd[at_via]).max() > 0.1


def test_ros2_export_round_trips_through_cdr(route, tmp_path, two_legs):
    from ros2_cdr import cdr_round_trip

    out = tmp_path / "route.yaml"
    r = run("motion", str(route), "--format", "ros2", "--out", str(out))
    assert r.returncode == 0, r.stderr
    assert "route (2 segment(s)" in r.stdout
    assert not (tmp_path / "route_partner.yaml").exists()  # a route has no partner
    d = yaml.load(out.read_text(), Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))
    back = cdr_round_trip(d)
    q = np.array([p.positions for p in back.points])
    t = np.array([p.time_from_start.sec + 1e-9 * p.time_from_start.nanosec for p in back.points])
    # The file holds the library's motion of the whole route, every float exactly.
    res = opah.PlanResult.from_json(route)
    want = res.path_trajectory()
    assert back.joint_names == res.robot().joint_names
    np.testing.assert_array_equal(q, want.q)
    np.testing.assert_allclose(t, want.t, atol=1e-9)
    assert (np.diff(t) > 0).all()
    tcp = _tcp(res.robot(), q[[0, -1]])
    np.testing.assert_allclose(tcp, [two_legs["start"], two_legs["goal"]], atol=1e-6)


def test_report_of_a_route(route, tmp_path):
    out = tmp_path / "route.html"
    r = run("report", str(route), "--out", str(out))
    assert r.returncode == 0, r.stderr
    text = out.read_text(encoding="utf-8")
    assert "A route of 2 segment(s)" in text and "Route segments" in text
    assert "(0.5, 0, 0.36)" in text  # the via point ends segment 0 and starts segment 1
    assert '"name":"route"' in text  # the 3-D scene's trace of the whole path
    assert "Joint profiles" in text and "Whole arm:" in text
    assert "tool on its flange (robotiq_2f85)" in text
    assert "Best pairs" not in text  # a route has no pairs
