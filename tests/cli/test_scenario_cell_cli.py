"""The scenario file's arm cell on the command line: ``opah plan``, ``opah motion`` and
``opah report`` use its ``tool`` and ``tool_orientation`` by default, the options override
them, and a bad cell is one line naming the file and the field, with nothing written."""

from __future__ import annotations

import csv
import json
import subprocess
import sys

import numpy as np
import pytest

import opah
from opah.curve.reference import end_frame

CELL = """start = [0.45, 0.2, 0.3]
goal = [0.45, -0.2, 0.3]
units = "m"
margin = 0.05
tool = "robotiq_2f85"
tool_orientation = {orientation}
[[obstacles]]
type = "box"
center = [0.45, 0.0, 0.12]
half_extents = [0.1, 0.1, 0.02]
"""
DOWN = "{ axis = [0, 0, -1] }"  # the gripper pointing down, 2° by default


def run(*args):
    return subprocess.run([sys.executable, "-m", "opah.cli", *args], capture_output=True, text=True)


def _cell(tmp_path, orientation=DOWN, name="cell.toml"):
    p = tmp_path / name
    p.write_text(CELL.format(orientation=orientation), encoding="utf-8")
    return p


def _tool_z(path):
    """(n, 3) the TCP frame's z axis at every row of a motion CSV, by numpy forward kinematics
    of the gripper-carrying Gen3 (opah.curve.reference.end_frame)."""
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    q = np.array([[float(r[f"q_joint_{j}"]) for j in range(1, 8)] for r in rows])
    joints = opah.robot.gen3(tool="robotiq_2f85").joints
    return np.array([end_frame(joints, qi)[0][:, 2] for qi in q])


def test_motion_and_report_hold_the_files_cell_by_default(tmp_path):
    r = run("plan", str(_cell(tmp_path)), "--out", str(tmp_path / "d"), "--quiet")
    assert r.returncode == 0, r.stderr
    result = tmp_path / "d" / "result.json"
    d = json.loads(result.read_text(encoding="utf-8"))
    assert d["scenario"]["tool"] == "robotiq_2f85"
    assert d["scenario"]["tool_orientation"]["axis"] == [0.0, 0.0, -1.0]
    r = run("motion", str(result), "--out", str(tmp_path / "m.csv"))
    assert r.returncode == 0, r.stderr
    z = _tool_z(tmp_path / "m.csv")
    angle = np.arctan2(np.linalg.norm(np.cross(z, [0, 0, -1]), axis=1), -z[:, 2])
    assert angle.max() <= np.radians(2)
    # --tool-axis none overrides it: position-only IK lets the gripper tilt past 2°.
    r = run("motion", str(result), "--tool-axis", "none", "--out", str(tmp_path / "free.csv"))
    assert r.returncode == 0, r.stderr
    assert "holding" not in r.stdout
    z = _tool_z(tmp_path / "free.csv")
    assert np.arctan2(np.linalg.norm(np.cross(z, [0, 0, -1]), axis=1), -z[:, 2]).max() > 0.1
    r = run("report", str(result), "--out", str(tmp_path / "r.html"))
    assert r.returncode == 0, r.stderr
    page = (tmp_path / "r.html").read_text(encoding="utf-8")
    assert "of the tool on its flange (robotiq_2f85)" in page and "arm cell: tool" in page


def test_plan_options_override_the_files_cell(tmp_path):
    cell = str(_cell(tmp_path))
    r = run("plan", cell, "--arm-clearance", "0.005", "--json", "--quiet")
    assert r.returncode == 0, r.stderr
    stage = json.loads(r.stdout)["settings"]["arm_clearance"]
    assert stage["tool"]["name"] == "robotiq_2f85"
    assert stage["orientation"]["axis"] == [0.0, 0.0, -1.0]
    r = run(
        "plan", cell, "--arm-clearance", "0.005", "--tool", "none", "--tool-axis", "none",
        "--json", "--quiet",
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    stage = json.loads(r.stdout)["settings"]["arm_clearance"]
    assert stage["tool"] is None and stage["orientation"] is None
    r = run("plan", cell, "--arm-clearance", "0.005", "--tool-axis=0,1,0", "--json", "--quiet")
    assert json.loads(r.stdout)["settings"]["arm_clearance"]["orientation"]["axis"] == [0, 1, 0]


@pytest.mark.parametrize(
    ("orientation", "match"),
    [
        ("{ axis = [nan, 0, 0] }", "tool_orientation.axis: tool_orientation.axis[0] = nan is not"),
        ("{ axis = [1, 1, 0] }", "tool_orientation.axis: expected a unit vector"),
        ("{ axis = [0, 0, 1], tolerance_rad = inf }", "tool_orientation.tolerance_rad"),
        ("{ axis = [0, 0, 1], spin = 1 }", "tool_orientation: unknown field"),
    ],
)
def test_a_bad_cell_is_one_line_and_writes_nothing(tmp_path, orientation, match):
    bad = _cell(tmp_path, orientation, "bad.toml")
    for cmd in (["plan", str(bad), "--arm-clearance", "0.02"], ["check", str(bad)]):
        r = run(*cmd, "--out", str(tmp_path / "o")) if cmd[0] == "plan" else run(*cmd)
        assert r.returncode == 1, r.stderr
        assert len(r.stderr.strip().splitlines()) == 1, r.stderr
        assert f"bad.toml: {match}" in r.stderr, r.stderr
    assert not (tmp_path / "o").exists()


def test_an_unknown_tool_is_one_line(tmp_path):
    bad = tmp_path / "bad.json"
    text = CELL.format(orientation=DOWN).replace("robotiq_2f85", "robotiq_3f")
    bad.write_text(json.dumps(opah.scenario.tomllib.loads(text)), encoding="utf-8")
    r = run("plan", str(bad), "--arm-clearance", "0.02")
    assert r.returncode == 1 and len(r.stderr.strip().splitlines()) == 1
    assert 'bad.json: tool: expected one of "robotiq_2f85", "none"' in r.stderr


def test_a_hostile_cell_in_a_result_file_is_one_line(tmp_path):
    r = run("plan", str(_cell(tmp_path)), "--out", str(tmp_path), "--quiet")
    assert r.returncode == 0, r.stderr
    d = json.loads((tmp_path / "result.json").read_text(encoding="utf-8"))
    d["scenario"]["tool_orientation"]["axis"] = [0.0, 0.0, 1e300]
    (tmp_path / "bad.json").write_text(json.dumps(d), encoding="utf-8")
    for cmd, out in (("motion", "m.csv"), ("report", "r.html")):
        r = run(cmd, str(tmp_path / "bad.json"), "--out", str(tmp_path / out))
        assert r.returncode == 1 and len(r.stderr.strip().splitlines()) == 1, r.stderr
        assert "bad.json" in r.stderr and "tool_orientation.axis: expected a unit" in r.stderr
        assert not (tmp_path / out).exists()
