"""PlanResult's shortcuts (opah.planning.result): the arm and tool orientation a plan was made
for (`robot`, `orientation`), the motion along its path (`path_trajectory`) and its two files
(`write`). The TCP is checked with a numpy forward kinematics of the URDF joints
(opah.curve.reference.end_frame) against the scenario's start and goal mapped by the placement;
the files are read back with the json module."""

from __future__ import annotations

import dataclasses
import errno
import json
from pathlib import Path

import numpy as np
import pytest

import opah
from opah.curve.reference import end_frame
from opah.paper.examples import paper
from opah.planning.result import PlanResult, as_result
from opah.robot import Placement, Tool, ToolOrientation, gen3, path_motion, placement_for

FEW = {"n_points": 20, "n_waypoints": 4}
DOWN = ToolOrientation(axis=(0.0, 0.0, -1.0), tolerance_rad=0.05)


@pytest.fixture(scope="module")
def plan() -> PlanResult:
    return opah.plan(paper(1), samples=300, seed=0, keep=20)


def _tcp(robot, q) -> np.ndarray:
    return np.array([end_frame(robot.joints, qi)[1] for qi in q])


def _with(plan, **changes) -> PlanResult:
    return dataclasses.replace(plan, **changes)


def test_the_motion_runs_along_the_best_curve_from_the_plans_placement(plan):
    placement = placement_for(plan.scenario)
    assert placement != Placement("cm")  # Example 1's cell is offset from the base
    traj = plan.path_trajectory(**FEW)
    ends = placement.apply(np.array([plan.scenario.start, plan.scenario.goal]))
    np.testing.assert_allclose(_tcp(gen3(), traj.q[[0, -1]]), ends, atol=1e-6)
    want = path_motion(plan.best, gen3(), placement, "trapezoidal", orientation=None, **FEW)
    np.testing.assert_array_equal(traj.q, want.q)
    np.testing.assert_array_equal(traj.t, want.t)


def test_the_robot_placement_and_time_law_given_are_used(plan):
    arm = gen3(tool=Tool.robotiq_2f85())
    traj = plan.path_trajectory(arm, Placement("cm"), "jerk_limited", **FEW)
    ends = Placement("cm").apply(np.array([plan.scenario.start, plan.scenario.goal]))
    np.testing.assert_allclose(_tcp(arm, traj.q[[0, -1]]), ends, atol=1e-6)
    want = path_motion(plan.best, arm, Placement("cm"), "jerk_limited", **FEW)
    np.testing.assert_array_equal(traj.q, want.q)
    assert traj.t[-1] != plan.path_trajectory(arm, Placement("cm"), **FEW).t[-1]


def test_a_route_moves_along_every_segment_as_one_motion():
    sc = opah.Scenario(start=[0, 0, 0], goal=[3, 0, 0], obstacles=[], candidates="chord")
    halves = [
        opah.Curve([[0.0, 0, 0], [0.5, 0, 0], [1.0, 0, 0], [1.5, 0, 0]]),
        opah.Curve([[1.5, 0, 0], [2.0, 0, 0], [2.5, 0, 0], [3.0, 0, 0]]),
    ]
    routed = PlanResult("ok", sc, route_path=opah.Path(halves))
    traj = routed.path_trajectory(n_points=30, n_waypoints=None)
    placement = placement_for(sc)
    tcp = _tcp(gen3(), traj.q)
    np.testing.assert_allclose(
        tcp[[0, -1]], placement.apply(np.array([sc.start, sc.goal])), atol=1e-6
    )
    # Through the join without a stop there: one motion over both segments.
    want = path_motion(routed.path, gen3(), placement, n_points=30, n_waypoints=None)
    np.testing.assert_array_equal(traj.q, want.q)


def test_an_infeasible_plan_has_no_motion(plan):
    none = PlanResult("infeasible", plan.scenario, "nothing clears")
    with pytest.raises(opah.OpahError) as e:
        none.path_trajectory()
    assert str(e.value) == "the plan is infeasible: nothing clears"


def test_the_orientation_is_the_arm_stages_else_the_scenarios(plan):
    cell = plan.scenario.replace(tool_orientation=DOWN)
    assert _with(plan, scenario=cell).orientation() == DOWN  # no arm stage
    assert plan.orientation() is None
    held = {"axis": [0.0, 1.0, 0.0], "tolerance_rad": 0.1}
    staged = _with(plan, scenario=cell, settings={"arm_clearance": {"orientation": held}})
    assert staged.orientation() == ToolOrientation(axis=(0.0, 1.0, 0.0), tolerance_rad=0.1)
    # An arm stage that held none: position-only IK, whatever the scenario says.
    for record in ({}, None, {"orientation": None}, {"tool": None}):
        assert _with(plan, scenario=cell, settings={"arm_clearance": record}).orientation() is None


def test_a_bad_orientation_in_the_settings_is_named(plan):
    bad = _with(plan, settings={"arm_clearance": {"orientation": {"axis": [2.0, 0.0, 0.0]}}})
    with pytest.raises(opah.OpahError) as e:
        bad.orientation()
    assert str(e.value) == (
        "settings.arm_clearance.orientation.axis: expected a unit vector, its length is 2"
    )


def test_the_robot_is_the_arm_stages_else_the_scenarios(plan):
    tool = Tool.robotiq_2f85()
    cell = plan.scenario.replace(tool="robotiq_2f85")
    assert _with(plan, scenario=cell).robot().tool == tool
    staged = {"arm_clearance": {"tool": tool.to_dict()}}
    assert _with(plan, settings=staged).robot().tool == tool
    for record in ({}, None):
        assert _with(plan, scenario=cell, settings={"arm_clearance": record}).robot().tool is None


def test_the_motion_holds_the_orientation_unless_told_otherwise(plan):
    held = _with(plan, settings={"arm_clearance": {"orientation": DOWN.to_dict()}})
    traj = held.path_trajectory(n_points=12, n_waypoints=None)
    z = np.array([end_frame(gen3().joints, q)[0][:, 2] for q in traj.q])
    angle = np.arccos(np.clip(z @ np.array(DOWN.axis), -1.0, 1.0))
    assert angle.max() <= DOWN.tolerance_rad
    free = held.path_trajectory(n_points=12, n_waypoints=None, orientation=None)
    z = np.array([end_frame(gen3().joints, q)[0][:, 2] for q in free.q])
    assert np.arccos(np.clip(z @ np.array(DOWN.axis), -1.0, 1.0)).max() > 0.5


def test_write_puts_both_files_into_a_new_nested_folder(plan, tmp_path):
    folder = tmp_path / "a" / "b"
    res, cand = plan.write(folder)
    assert (res, cand) == (folder / "result.json", folder / "candidates.csv")
    assert res.read_text(encoding="utf-8") == plan.to_json() + "\n"
    assert json.loads(res.read_text(encoding="utf-8")) == plan.to_dict()
    assert cand.read_text(encoding="utf-8") == plan.candidates.csv()
    assert sorted(p.name for p in folder.iterdir()) == ["candidates.csv", "result.json"]
    # Again into the folder that now exists: both replaced.
    other = opah.plan(paper(1), samples=300, seed=1, keep=5)
    assert other.write(folder) == (res, cand)
    assert json.loads(res.read_text(encoding="utf-8")) == other.to_dict()
    assert cand.read_text(encoding="utf-8") == other.candidates.csv()


def test_the_motion_is_of_the_plans_arm_with_its_tool(plan):
    tooled = _with(plan, scenario=plan.scenario.replace(tool="robotiq_2f85"))
    traj = tooled.path_trajectory(**FEW)
    arm = gen3(tool=Tool.robotiq_2f85())
    ends = placement_for(plan.scenario).apply(np.array([plan.scenario.start, plan.scenario.goal]))
    np.testing.assert_allclose(_tcp(arm, traj.q[[0, -1]]), ends, atol=1e-6)  # the gripper's TCP
    assert np.linalg.norm(_tcp(gen3(), traj.q[[0]])[0] - ends[0]) > 0.1  # not the flange's


def test_a_failed_write_raises_its_own_error_when_its_new_folder_cannot_go(
    plan, tmp_path, monkeypatch
):
    # A full disk, and the new folder cannot be removed after it (another process put a file
    # there): the caller gets the disk's error, not one from the clean-up.
    def full(self, data, *a, **k):
        raise OSError(errno.ENOSPC, "No space left on device")

    def busy(self):
        raise OSError(errno.ENOTEMPTY, "Directory not empty")

    monkeypatch.setattr(Path, "write_text", full)
    monkeypatch.setattr(Path, "rmdir", busy)
    with pytest.raises(OSError) as e:
        plan.write(tmp_path / "new")
    assert e.value.errno == errno.ENOSPC


def test_curve_names_are_the_papers_and_the_chords_is_chord(plan):
    # Example 1 has m = 10 polygons: r_k for polygon k − 1, r_{k+10} for its partner.
    assert (plan.curve_name(1), plan.curve_name(1, True), plan.curve_name(9)) == (
        "r_2",
        "r_12",
        "r_10",
    )
    chord = PlanResult("ok", plan.scenario.replace(candidates="chord"))
    assert chord.curve_name(0) == chord.curve_name(0, partner=True) == "chord"


def test_as_result_takes_a_result_only_and_says_how_to_read_a_file(plan, tmp_path):
    assert as_result(plan) is plan
    for path in ("result.json", tmp_path / "result.json"):
        with pytest.raises(opah.OpahError) as e:
            as_result(path)
        kind = type(path).__name__
        assert str(e.value) == (
            f"result: expected an opah.PlanResult, got {kind} (read the file with "
            "opah.PlanResult.from_json first)"
        )
    with pytest.raises(opah.OpahError) as e:
        as_result(plan.to_dict())
    assert str(e.value) == "result: expected an opah.PlanResult, got dict"


def test_the_surface_joins_the_optimal_curve_to_its_pair(plan):
    s = plan.surface()
    assert s.curve_a.shape == plan.pair.best.shape == plan.best.shape
    assert s.curve_b.shape == plan.pair.other.shape != s.curve_a.shape
    np.testing.assert_array_equal(s.curve_a.control_points, plan.pair.best.control_points)


def test_the_joint_motion_is_of_the_arm_given_holding_the_plans_orientation(plan, monkeypatch):
    import opah.planning.result as result_module

    calls = []

    def record(curve, robot, placement, time_law, **options):
        calls.append((curve, robot, placement, time_law, options))
        return len(calls)

    monkeypatch.setattr(result_module, "path_motion", record)
    arm = gen3(tool=Tool.robotiq_2f85())
    held = _with(plan, settings={"arm_clearance": {"orientation": DOWN.to_dict()}})
    assert held.joint_trajectory(arm, n_points=5) == (1, 2)
    (c1, r1, p1, law1, o1), (c2, r2, p2, law2, o2) = calls
    assert (c1, c2) == (plan.pair.best, plan.pair.other)
    assert r1 is arm and r2 is arm and p1 == p2 == placement_for(plan.scenario)
    assert law1 == law2 == "trapezoidal" and o1 == o2 == {"orientation": DOWN, "n_points": 5}
    calls.clear()
    held.joint_trajectory(orientation=None)  # the caller's orientation wins
    assert calls[0][1].tool is None and calls[0][4] == {"orientation": None}
    calls.clear()
    held.joint_trajectory(time_law="jerk_limited")
    assert [c[3] for c in calls] == ["jerk_limited", "jerk_limited"]
    assert calls[1][1].tool is None and calls[1][4] == {"orientation": DOWN}


def test_a_bad_tool_in_the_settings_is_named(plan):
    with pytest.raises(opah.OpahError) as e:
        _with(plan, settings={"arm_clearance": {"tool": []}}).robot()
    assert str(e.value) == "settings.arm_clearance.tool: expected a mapping, got list"
