"""The Kortex export of the default plan, read back through Base.proto's message layout.

The reference is protobuf itself (tests/kortex_proto.py): a descriptor of ``Kinova.Api.Base.PreComputedJointTrajectory``
built here from its fields as Kinova's API documents them (``mode``, a
``TrajectoryContinuityMode``; ``trajectory_elements``, each with repeated float
``joint_angles`` (°), ``joint_speeds`` (°/s), ``joint_accelerations`` (°/s²) and a float
``time_from_start`` (s)). The JSON opah writes is parsed by ``json_format.Parse`` into that
message, serialised to the wire format and parsed back, and every constraint of Kinova's
``PlayPreComputedJointTrajectory`` page is checked on the float32 values the arm would get.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from kortex_proto import check_documented_constraints, read_back
from opah.planning import PlanResult
from opah.robot import gen3


def run(*args, cwd):
    return subprocess.run(
        [sys.executable, "-m", "opah.cli", *args], capture_output=True, text=True, cwd=cwd
    )


@pytest.fixture(scope="module")
def default_plan(tmp_path_factory):
    d = tmp_path_factory.mktemp("plan")
    r = run("plan", "--out", str(d), "--quiet", cwd=d)
    assert r.returncode == 0, r.stderr
    return d


def test_default_plan_exports_to_kortex(default_plan):
    d = default_plan
    # The paper's Example 1 at its placement: the bracelet enters its point obstacles, so the
    # export check refuses it in one line and writes nothing.
    r = run("motion", "result.json", "--format", "kortex", "--out", "t.json", cwd=d)
    assert r.returncode == 1 and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert "nothing written: whole arm (tool: no tool): bracelet_link enters obstacles[" in r.stderr
    assert "--unchecked" in r.stderr and not list(d.glob("t*.json"))
    # The format itself fits Kortex: with the check waived, every documented constraint holds.
    r = run("motion", "result.json", "--format", "kortex", "--out", "t.json", "--unchecked", cwd=d)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("time-optimal joint motion")
    assert r.stderr.startswith("opah: warning: --unchecked:")
    result = PlanResult.from_json(d / "result.json")
    for name in ("t.json", "t_partner.json"):
        back, t, q, qd, qdd = read_back(d / name)
        check_documented_constraints(back, t, q, qd, qdd)
    # The first point is the plan's first configuration (the arm must stand there).
    best, _ = result.joint_trajectory(robot=gen3(), time_law="time_optimal", n_points=200)
    back, t, q, *_ = read_back(d / "t.json")
    np.testing.assert_allclose(q[0], np.degrees(best.q[0]), atol=1e-4)


def test_from_prepends_a_move_and_max_accel_overrides(default_plan):
    d = default_plan
    home = "0,15,180,-130,0,55,90"
    args = ("motion", "result.json", "--format", "kortex", "--from", home, "--unchecked")
    r = run(*args, "--max-accel", "4.94", "--out", "m.json", cwd=d)
    assert r.returncode == 0, r.stderr
    back, t, q, qd, qdd = read_back(d / "m.json")
    amax = math.degrees(4.94)
    check_documented_constraints(back, t, q, qd, qdd, amax=amax)
    np.testing.assert_allclose(q[0], [0, 15, 180, -130, 0, 55, 90], atol=1e-4)
    assert not qd[0].any() and np.abs(qdd).max() > 0.9 * amax  # it uses the limit given
    # Refusals name the limit, the joint, the time and the way out, in one line.
    r = run(*args, "--law", "trapezoidal", "--out", "n.json", cwd=d)
    assert r.returncode == 1 and len(r.stderr.strip().splitlines()) == 1
    assert "at most 30000 points" in r.stderr and "--max-accel" in r.stderr
    assert not (d / "n.json").exists() and not (d / "n_partner.json").exists()


def test_to_kortex_checks_the_gen3_without_a_robot():
    from opah.robot import JointTrajectory, time_optimal
    from opah.robot.export import ExportError, KortexLimits, to_kortex

    robot = gen3()
    q = np.array([robot.home, robot.home + np.radians([5, 3, 0, 2, 0, 0, 0])])
    lim = KortexLimits()
    vmax, amax = lim.radians()
    tr = time_optimal(q, robot=robot, max_velocity=vmax, max_acceleration=amax, dt=1e-3)
    to_kortex(tr)  # within every limit
    six = JointTrajectory(
        t=tr.t,
        q=tr.q[:, :6],
        qd=tr.qd[:, :6],
        qdd=tr.qdd[:, :6],
        joint_names=tr.joint_names[:6],
        law="x",
    )
    with pytest.raises(ExportError, match="6 joints, the gen3 has 7"):
        to_kortex(six)
    over = np.array(tr.q)
    over[:, 1] += 3.0  # joint 2 beyond Kinova's limit
    bad = JointTrajectory(t=tr.t, q=over, qd=tr.qd, qdd=tr.qdd, joint_names=tr.joint_names, law="x")
    with pytest.raises(ExportError, match="position limit of joint_2"):
        to_kortex(bad)
    with pytest.raises(Exception, match="max_acceleration"):
        KortexLimits(max_acceleration=float("nan"))
    assert json.loads(to_kortex(tr))["mode"] == "TRAJECTORY_CONTINUITY_MODE_POSITION"


def test_a_route_exports_to_kortex(tmp_path, two_legs):
    pytest.importorskip("ompl")
    (tmp_path / "via.json").write_text(json.dumps(two_legs), encoding="utf-8")
    r = run("plan", "via.json", "--out", ".", "--quiet", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    args = ("motion", "result.json", "--format", "kortex", "--out", "route.json")
    r = run(*args, "--max-accel", "4.94", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert not (tmp_path / "route_partner.json").exists()  # one motion over both segments
    # Checked as written (1 ms, time-optimal): the route keeps every link clear of the box.
    assert "checked route (2 segment(s)" in r.stdout and "every link proved ≥" in r.stdout
    back, t, q, qd, qdd = read_back(tmp_path / "route.json")
    check_documented_constraints(back, t, q, qd, qdd, amax=math.degrees(4.94))
    result = PlanResult.from_json(tmp_path / "result.json")
    assert len(result.path) == 2
    # The first and last points put the flange on the route's start and goal.
    robot = gen3()
    ends = [robot.fk(np.radians(q[k].astype(np.float64)))[:3, 3] for k in (0, -1)]
    np.testing.assert_allclose(ends, [two_legs["start"], two_legs["goal"]], atol=2e-5)
