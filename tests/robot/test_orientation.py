"""The tool's orientation along a path (:class:`opah.robot.ToolOrientation`): IK holds a tool
axis with the roll free, or a whole rotation; the timed motion keeps it within its tolerance;
bad values name their field.

References: a numpy forward kinematics of the URDF joints (:func:`opah.curve.reference.end_frame`)
for the TCP frame, and numpy's angle between two vectors.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

import opah
from opah import Curve
from opah.curve.reference import end_frame
from opah.robot import Placement, ToolOrientation, gen3, path_motion, solve_ik

#: A line in front of the arm, across the shelf's compartment height (base frame, m).
LINE = np.array([[0.6, -0.15 + 0.01 * k, 0.25 + 0.004 * k] for k in range(31)])
X = (1.0, 0.0, 0.0)


@pytest.fixture(scope="module")
def robot():
    return gen3(tool="robotiq_2f85")


def _angle(u, v):
    u, v = np.asarray(u, float), np.asarray(v, float)
    return np.arctan2(np.linalg.norm(np.cross(u, v), axis=-1), (u * v).sum(-1))


def _frames(robot, q):
    return [end_frame(robot.joints, qi) for qi in q]


def test_ik_holds_the_axis_and_leaves_the_roll_free(robot):
    sol = solve_ik(robot, LINE, ToolOrientation(axis=X))
    frames = _frames(robot, sol.q)
    p = np.array([f[1] for f in frames])
    z = np.array([f[0][:, 2] for f in frames])
    x = np.array([f[0][:, 0] for f in frames])
    np.testing.assert_allclose(p, LINE, atol=1e-8)
    assert _angle(z, X).max() < 1e-8
    np.testing.assert_allclose(sol.rot_error, _angle(z, X), atol=1e-9)
    # The roll is not held: the fingers' opening direction turns about the axis.
    assert _angle(x[0], x[-1]) > 1e-4
    # Position-only IK, for comparison, tilts the tool.
    free = solve_ik(robot, LINE)
    zf = np.array([f[0][:, 2] for f in _frames(robot, free.q)])
    assert _angle(zf, X).max() > math.radians(5)


def test_ik_holds_a_whole_rotation(robot):
    rot = robot.fk(robot.home)[:3, :3]
    sol = solve_ik(robot, LINE, {"rotation": rot.tolist()})
    for r, _ in _frames(robot, sol.q):
        assert np.abs(r - rot).max() < 1e-8


@pytest.mark.parametrize("law", ["trapezoidal", "jerk_limited", "time_optimal"])
def test_every_time_law_keeps_the_tolerance(robot, law):
    curve = Curve([LINE[0], LINE[10], LINE[20], LINE[30]])
    # 0.05°: through the default 10 waypoints the joint-linear laws turn the tool 0.084°.
    held = ToolOrientation(axis=X, tolerance_rad=math.radians(0.05))
    traj = path_motion(curve, robot, Placement("m"), law, orientation=held)
    z = np.array([f[0][:, 2] for f in _frames(robot, traj.q)])
    worst = _angle(z, X).max()
    assert worst <= held.tolerance_rad
    assert traj.info["orientation_deviation"] == pytest.approx(worst, abs=1e-9)
    if law != "time_optimal":
        # Waypoints were added to keep it.
        assert len(traj.info["waypoint_index"]) > 10


def test_a_tolerance_the_law_cannot_keep_is_unreachable(robot):
    curve = Curve([LINE[0], LINE[10], LINE[20], LINE[30]])
    held = ToolOrientation(axis=X, tolerance_rad=1e-9)
    with pytest.raises(opah.UnreachableError, match=r"orientation: .* more than its tolerance"):
        path_motion(curve, robot, Placement("m"), "trapezoidal", orientation=held, n_points=20)


def test_an_axis_the_arm_cannot_hold_is_unreachable(robot):
    # Pointing straight back at the base from in front of it: joint 4 runs into its limit.
    with pytest.raises(opah.UnreachableError, match=r"unreachable: .* \(orientation: holding"):
        solve_ik(robot, LINE, ToolOrientation(axis=(-1.0, 0.0, 0.0)))


def test_cli_motion_with_an_axis_the_arm_cannot_hold_is_one_line(tmp_path, two_legs):
    (tmp_path / "via.json").write_text(json.dumps(two_legs), encoding="utf-8")
    assert (
        run("plan", str(tmp_path / "via.json"), "--out", str(tmp_path), "--quiet").returncode == 0
    )
    res = str(tmp_path / "result.json")
    ok = run("motion", res, "--tool-axis", "1,0,0", "--out", str(tmp_path / "ok.csv"))
    assert ok.returncode == 0 and "holding ToolOrientation(axis=(1.0, 0.0, 0.0)" in ok.stdout
    r = run("motion", res, "--tool-axis=-1,0,0", "--out", str(tmp_path / "m.csv"))
    assert r.returncode == 1 and len(r.stderr.strip().splitlines()) == 1
    assert "unreachable" in r.stderr and "orientation: holding the tool" in r.stderr
    assert not (tmp_path / "m.csv").exists()


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"axis": (float("nan"), 0, 0)}, r"^axis: .*not finite"),
        ({"axis": (1e300, 0, 0)}, r"^axis: expected a unit vector"),
        ({"axis": (1, 1, 0)}, r"^axis: expected a unit vector, its length is 1.41421"),
        ({"axis": (1, 0)}, r"^axis: expected 3 numbers"),
        ({"axis": "x"}, r"^axis"),
        ({"rotation": np.eye(3) * 2}, r"^rotation: not a rotation matrix"),
        ({"rotation": np.eye(2)}, r"^rotation: expected shape \(3, 3\)"),
        ({"axis": X, "tolerance_rad": 0.0}, r"^tolerance_rad: expected an angle in \(0, π/2\]"),
        ({"axis": X, "tolerance_rad": float("nan")}, r"^tolerance_rad"),
        ({"axis": X, "tolerance_rad": 2.0}, r"^tolerance_rad"),
        ({"axis": X, "tolerance_rad": "0.1"}, r"^tolerance_rad: expected an angle in rad"),
        ({"axis": X, "tolerance_rad": 0.1 + 0j}, r"^tolerance_rad: expected an angle in rad"),
        # Without its unit the name is refused, pointing at the new one.
        ({"axis": X, "tolerance": 0.1}, r"^tolerance: the unit is ambiguous; write tolerance_rad"),
        ({}, r"exactly one of axis and rotation"),
        ({"axis": X, "rotation": np.eye(3)}, r"exactly one of axis and rotation"),
    ],
)
def test_bad_values_name_the_field(kwargs, match):
    with pytest.raises(opah.OpahError, match=match):
        ToolOrientation(**kwargs)


def test_a_held_rotation_is_a_read_only_copy_of_the_callers():
    r = np.eye(3)
    held = ToolOrientation(rotation=r)
    r[:] = 0.0  # the caller's array changes; the validated orientation does not
    assert np.array_equal(held.rotation, np.eye(3))
    with pytest.raises(ValueError):
        held.rotation[0, 0] = 2.0


def test_the_stage_names_its_option():
    with pytest.raises(opah.OpahError, match=r"arm_options.orientation.axis: expected a unit"):
        opah.plan(
            opah.examples.scene("shelf"),
            arm_clearance=0.0,
            arm_options={"orientation": {"axis": [2, 0, 0]}},
        )
    with pytest.raises(opah.OpahError, match=r"arm_options.orientation: unknown field"):
        opah.plan(
            opah.examples.scene("shelf"), arm_clearance=0.0, arm_options={"orientation": {"ax": 1}}
        )


def run(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "opah.cli", *args], capture_output=True, text=True, cwd=cwd
    )


@pytest.mark.parametrize(
    "extra, match",
    [
        (["--tool-axis", "nan,0,0"], "--tool-axis: expected 3 comma-separated numbers"),
        (["--tool-axis", "1,1,0"], "--tool-axis: expected a unit vector"),
        (["--tool-axis", "1,0"], "--tool-axis: expected 3 comma-separated numbers"),
        (["--tool-axis", "1,0,0", "--tool-axis-tolerance-deg", "0"], "--tool-axis-tolerance-deg"),
        (["--tool-axis", "1,0,0", "--tool-axis-tolerance-deg", "inf"], "--tool-axis-tolerance-deg"),
        (["--tool-axis-tolerance-deg", "2"], "--tool-axis-tolerance-deg: needs --tool-axis"),
        # The old name, whose unit was ambiguous, points at the new one.
        (
            ["--tool-axis", "1,0,0", "--tool-axis-tolerance", "2"],
            "--tool-axis-tolerance: the unit is ambiguous: write --tool-axis-tolerance-deg",
        ),
    ],
)
def test_cli_bad_axis_is_one_line(tmp_path, extra, match):
    shelf = opah.scenes.scene_path("shelf")
    r = run("plan", str(shelf), "--arm-clearance", "0", *extra, "--out", str(tmp_path / "o"))
    assert r.returncode == 1, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and match in r.stderr
    assert not (tmp_path / "o").exists()


def test_cli_axis_needs_the_arm_check(tmp_path):
    r = run("plan", str(opah.scenes.scene_path("shelf")), "--tool-axis", "1,0,0")
    assert r.returncode == 1 and "--tool-axis: needs --arm-clearance" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_a_hostile_orientation_in_a_result_file_is_one_line(tmp_path):
    shelf = opah.scenes.scene_path("shelf")
    r = run(
        "plan", str(shelf), "--arm-clearance", "0", "--tool", "robotiq_2f85", "--tool-axis",
        "1,0,0", "--out", str(tmp_path), "--quiet",
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    d = json.loads((tmp_path / "result.json").read_text(encoding="utf-8"))
    d["settings"]["arm_clearance"]["orientation"]["axis"] = [0.0, 0.0, 1e300]
    (tmp_path / "bad.json").write_text(json.dumps(d), encoding="utf-8")
    for cmd, out in (("motion", "m.csv"), ("report", "r.html")):
        r = run(cmd, str(tmp_path / "bad.json"), "--out", str(tmp_path / out))
        assert r.returncode == 1 and len(r.stderr.strip().splitlines()) == 1
        assert "settings.arm_clearance.orientation.axis: expected a unit vector" in r.stderr
        assert "bad.json" in r.stderr and not (tmp_path / out).exists()
