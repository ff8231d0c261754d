"""``opah plan --arm-clearance`` on a scene the route stage plans (no point obstacles): the
whole arm is checked along the route, with the tool, and a route the arm cannot follow clear
is infeasible — not "ok" with the arm never looked at.
"""

from __future__ import annotations

import json
import subprocess
import sys
from importlib import resources

import numpy as np
import pytest

import opah
from opah.curve.reference import capsule_segments, end_frame, segment_box_distance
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


def _dense_minimum(robot, traj, scenario):
    """Per capsule, the smallest distance (m) to the scenario's boxes over every sample of the
    motion and the joint-space midpoint of every interval, by numpy alone: the URDF's frames
    (opah.curve.reference.link_frames) and a golden-section segment–box distance."""
    q = np.concatenate([traj.q, 0.5 * (traj.q[1:] + traj.q[:-1])])
    seg = np.array([capsule_segments(robot, qi) for qi in q])  # (m, k, 2, 3)
    radii = np.array([c.radius for c in robot.collision])
    d = np.full(seg.shape[:2], np.inf)
    for ob in scenario.to_dict()["obstacles"]:
        assert ob["type"] == "box"
        box = segment_box_distance(seg[:, :, 0], seg[:, :, 1], ob["center"], ob["half_extents"])
        d = np.minimum(d, box - radii)
    return dict(zip([c.link for c in robot.collision], d.min(axis=0), strict=True))


def _plan_shelf(tmp_path, *extra):
    # The shipped file declares its cell (tool and tool_orientation): nothing else is needed.
    with resources.as_file(SHELF) as shelf:
        return run(
            "plan", str(shelf), "--arm-clearance", "0.02", *extra, "--out", str(tmp_path),
            "--quiet",
        )  # fmt: skip


def test_the_shelf_file_declares_the_gripper_pointing_in():
    sc = opah.Scenario.from_file(SHELF)
    assert sc.tool == "robotiq_2f85"
    held = sc.tool_orientation
    assert held.axis == (1.0, 0.0, 0.0) and held.tolerance_rad == pytest.approx(np.radians(2), 1e-6)


def test_the_shelf_is_arm_clear_with_the_gripper_pointing_in(tmp_path):
    r = _plan_shelf(tmp_path)
    assert r.returncode == 0, r.stderr
    d = json.loads((tmp_path / "result.json").read_text(encoding="utf-8"))
    stage = d["settings"]["arm_clearance"]
    assert (
        d["status"] == "ok" and stage["chosen"] == 0 and stage["attempts"][0]["status"] == "clear"
    )
    assert stage["tool"]["name"] == "robotiq_2f85"
    assert stage["orientation"] == {
        "axis": [1.0, 0.0, 0.0],
        "tolerance_rad": pytest.approx(np.radians(2), 1e-6),
    }
    res = opah.PlanResult.from_json(tmp_path / "result.json")
    robot = res.robot()
    traj = res.path_trajectory()  # the motion the stage proved, as opah motion exports it
    # The certified whole-arm clearance, in min mode: every capsule ≥ the 20 mm asked for.
    check = arm_clearance(robot, traj, res.scenario.obstacles, traj.info["placement"])
    assert min(lc.lower_bound for lc in check.links) >= 0.02
    # Independently, numpy at every sample and interval midpoint: clear, and never below the
    # certified bound (the dense sweep sees configurations the samples do not).
    dense = _dense_minimum(robot, traj, res.scenario)
    assert min(dense.values()) > 0.02
    for lc in check.links:
        assert lc.lower_bound <= dense[lc.link] + 1e-9, lc.link
        assert lc.distance == pytest.approx(dense[lc.link], abs=2e-4), lc.link
    # The tool's z axis, from the numpy frames, stays within 2° of +x at every sample.
    tcp = [end_frame(robot.joints, qi) for qi in traj.q]
    np.testing.assert_allclose(tcp[0][1], res.path.evaluate(0.0), atol=1e-6)  # the TCP's
    z = np.array([rot[:, 2] for rot, _ in tcp])
    tol = res.scenario.tool_orientation.tolerance_rad  # the file's 0.0349066 rad: 2°, rounded
    assert np.arctan2(np.linalg.norm(np.cross(z, [1, 0, 0]), axis=1), z[:, 0]).max() <= tol
    assert traj.info["orientation_deviation"] <= tol
    # Exported, it passes the export's own check against the plan's 20 mm.
    r = run("motion", str(tmp_path / "result.json"), "--out", str(tmp_path / "m.csv"))
    assert r.returncode == 0, r.stderr
    assert "checked route" in r.stdout and "margin 20.0 mm; tool: robotiq_2f85)" in r.stdout


def test_without_the_axis_the_gripper_tilts_and_the_shelf_is_refused(tmp_path):
    # --tool-axis none overrides the file's tool_orientation; its tool stays on.
    r = _plan_shelf(tmp_path, "--tool-axis", "none")
    assert r.returncode == 2, r.stderr  # infeasible
    assert "the arm cannot follow the route 20.0 mm clear: bracelet_link" in r.stdout + r.stderr
    d = json.loads((tmp_path / "result.json").read_text(encoding="utf-8"))
    stage = d["settings"]["arm_clearance"]
    assert d["status"] == "infeasible" and stage["tool"]["name"] == "robotiq_2f85"
    assert stage["chosen"] is None and stage["orientation"] is None
    # Independently of the stage: position-only IK tilts the gripper, and the bracelet comes
    # closer to the middle board than the margin (numpy, at the motion's own configurations).
    scenario = opah.Scenario.from_file(SHELF)
    # The library's override: arm_options' orientation None holds none, as --tool-axis none.
    api = opah.plan(scenario, arm_clearance=0.02, arm_options={"orientation": None})
    assert api.status == "infeasible" and api.settings["arm_clearance"]["orientation"] is None
    assert api.robot().tool.name == "robotiq_2f85"
    route = opah.plan(scenario)  # the same route, without the arm stage
    robot = opah.robot.gen3(tool="robotiq_2f85")
    traj = path_motion(route.path.segments[0], robot, opah.robot.placement_for(scenario))
    dense = _dense_minimum(robot, traj, scenario)
    assert dense["bracelet_link"] < 0.02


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
