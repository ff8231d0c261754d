"""``opah plan --arm-clearance`` on a scene the route stage plans (no point obstacles): the
whole arm is checked along the route, with the tool, and a route the arm cannot follow clear
is infeasible — not "ok" with the arm never looked at.
"""

from __future__ import annotations

import json
import subprocess
import sys
from importlib import resources

import pytest

import opah
from opah.robot import arm_clearance, path_motion

pytest.importorskip("ompl")

SHELF = resources.files("opah").joinpath("data", "scenes", "shelf.toml")
BESIDE = {
    "name": "a board beside the path",
    "units": "m",
    "start": [0.45, 0.2, 0.3],
    "goal": [0.45, -0.2, 0.3],
    "margin": 0.05,
    "obstacles": [{"type": "box", "center": [0.45, 0.0, 0.12], "half_extents": [0.1, 0.1, 0.02]}],
}


def run(*args):
    return subprocess.run([sys.executable, "-m", "opah.cli", *args], capture_output=True, text=True)


def _recheck(result_path):
    """The route's motion with the result's arm, checked again in min mode (every link's
    certified bound and measured minimum)."""
    res = opah.PlanResult.from_json(result_path)
    robot = res.robot()
    traj = path_motion(res.path.segments[0], robot, opah.robot.placement_for(res.scenario))
    return arm_clearance(robot, traj, res.scenario.obstacles, traj.info["placement"])


def test_the_shelf_route_is_refused_for_the_gripper(tmp_path):
    with resources.as_file(SHELF) as shelf:
        r = run(
            "plan", str(shelf), "--arm-clearance", "0", "--tool", "robotiq_2f85",
            "--out", str(tmp_path), "--quiet",
        )  # fmt: skip
    assert r.returncode == 2, r.stderr  # infeasible
    assert "the arm cannot follow the route 0.0 mm clear" in r.stdout + r.stderr
    d = json.loads((tmp_path / "result.json").read_text(encoding="utf-8"))
    stage = d["settings"]["arm_clearance"]
    assert d["status"] == "infeasible" and stage["tool"]["name"] == "robotiq_2f85"
    assert stage["chosen"] is None and stage["attempts"][0]["status"] == "collides"
    # Independently of the stage: the route's own motion does enter the shelf's boards.
    scenario = opah.Scenario.from_file(shelf)
    route = opah.plan(scenario)  # the same route, without the arm stage
    robot = opah.robot.gen3(tool="robotiq_2f85")
    traj = path_motion(route.path.segments[0], robot, opah.robot.placement_for(scenario))
    check = arm_clearance(robot, traj, scenario.obstacles, traj.info["placement"])
    assert min(lc.distance for lc in check.links) < 0.0  # measured at a visited configuration


def test_a_clear_route_is_kept_with_its_tool(tmp_path):
    (tmp_path / "beside.json").write_text(json.dumps(BESIDE), encoding="utf-8")
    r = run(
        "plan", str(tmp_path / "beside.json"), "--arm-clearance", "0.005", "--tool",
        "robotiq_2f85", "--out", str(tmp_path / "plan"), "--quiet",
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    d = json.loads((tmp_path / "plan" / "result.json").read_text(encoding="utf-8"))
    stage = d["settings"]["arm_clearance"]
    assert d["status"] == "ok" and stage["chosen"] == 0 and stage["tool"]["name"] == "robotiq_2f85"
    assert stage["attempts"][0]["status"] == "clear"
    # Recomputed in min mode: every link and tool capsule is certified beyond the margin.
    check = _recheck(tmp_path / "plan" / "result.json")
    assert any(lc.link.startswith("tool:robotiq_2f85:") for lc in check.links)
    assert min(lc.lower_bound for lc in check.links) >= 0.005
