"""The tool a plan's arm stage carried is the one ``opah report`` and ``opah motion`` use.

A small cell in front of a Gen3 with the Robotiq 2F-85 (point obstacles well away from the
arm, so the whole-arm stage finds a clear candidate): planned with ``--arm-clearance`` and
``--tool``, the result file records the tool, and the report checks the gripper's capsules and
the motion puts the gripper's TCP, not the bare flange, on the path.
"""

from __future__ import annotations

import csv
import json
import subprocess
import sys

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

import opah
from kortex_proto import check_documented_constraints, read_back
from opah.robot import Tool, gen3

CELL = {
    "name": "gripper cell",
    "units": "m",
    "start": [0.45, 0.2, 0.35],
    "goal": [0.45, -0.2, 0.25],
    "margin": 0.08,
    "obstacles": [
        {"type": "point", "at": p}
        for p in ([0.55, 0.1, 0.45], [0.55, -0.1, 0.4], [0.35, 0.1, 0.2], [0.35, -0.1, 0.15])
    ],
}


def run(*args):
    return subprocess.run([sys.executable, "-m", "opah.cli", *args], capture_output=True, text=True)


@pytest.fixture(scope="module")
def planned(tmp_path_factory):
    d = tmp_path_factory.mktemp("cell")
    (d / "cell.json").write_text(json.dumps(CELL), encoding="utf-8")
    r = run(
        "plan", str(d / "cell.json"), "--samples", "300", "--arm-clearance", "0",
        "--tool", "robotiq_2f85", "--out", str(d / "plan"), "--quiet",
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    return d / "plan" / "result.json"


def test_result_records_the_tool(planned):
    stage = json.loads(planned.read_text(encoding="utf-8"))["settings"]["arm_clearance"]
    assert stage["tool"]["name"] == "robotiq_2f85"
    assert [a["status"] for a in stage["attempts"]][-1] == "clear"
    res = opah.PlanResult.from_json(planned)
    assert res.robot().tool == Tool.robotiq_2f85()
    # A plan without the arm stage is for the bare flange.
    assert opah.plan(opah.examples.paper(1), samples=20).robot().tool is None


def test_report_checks_the_tool(planned, tmp_path):
    out = tmp_path / "r.html"
    r = run("report", str(planned), "--out", str(out))
    assert r.returncode == 0, r.stderr
    page = out.read_text(encoding="utf-8")
    for part in ("base", "left_finger", "right_finger"):
        assert f"tool:robotiq_2f85:{part}" in page
    assert "of the tool on its flange (robotiq_2f85)" in page


def _motion_q(path) -> np.ndarray:
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    return np.array([[float(row[f"q_joint_{j}"]) for j in range(1, 8)] for row in rows])


def test_motion_follows_the_tools_tcp(planned, tmp_path):
    res = opah.PlanResult.from_json(planned)
    ends = np.array([res.scenario.start, res.scenario.goal])
    out = tmp_path / "m.csv"
    r = run("motion", str(planned), "--points", "50", "--out", str(out))
    assert r.returncode == 0, r.stderr
    q = _motion_q(out)[[0, -1]]
    # The motion starts and ends with the gripper's TCP on the path's ends (IK to ~1e-6 m);
    # the bare flange is the TCP offset (0.12 m) short of them.
    assert np.linalg.norm(gen3(tool="robotiq_2f85").positions(q) - ends, axis=1).max() < 1e-5
    assert np.linalg.norm(gen3().positions(q) - ends, axis=1).min() > 0.1
    # --tool none: the bare flange follows the path instead.
    r = run("motion", str(planned), "--points", "50", "--tool", "none", "--out", str(out))
    assert r.returncode == 0, r.stderr
    q = _motion_q(out)[[0, -1]]
    assert np.linalg.norm(gen3().positions(q) - ends, axis=1).max() < 1e-5


def test_a_hostile_tool_in_the_result_is_one_line(planned, tmp_path):
    d = json.loads(planned.read_text(encoding="utf-8"))
    d["settings"]["arm_clearance"]["tool"]["capsules"][0]["radius"] = -0.01
    bad = tmp_path / "result.json"
    bad.write_text(json.dumps(d), encoding="utf-8")
    (tmp_path / "candidates.csv").write_bytes((planned.parent / "candidates.csv").read_bytes())
    for cmd in (["report", str(bad), "--out", str(tmp_path / "r.html")], ["motion", str(bad)]):
        r = run(*cmd)
        assert r.returncode == 1, r.stderr
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 and "settings.arm_clearance.tool" in lines[0], r.stderr
        assert "radius" in lines[0] and str(bad) in lines[0]


@pytest.mark.parametrize(
    "args, names",
    [
        (["--from", "nan,15,180,-130,0,55,90"], "--from"),
        (["--from", "1e300,15,180,-130,0,55,90"], "--from"),
        (["--from", "0,15,180"], "--from"),
        (["--points", "0"], "--points"),
        (["--points", "1000000000"], "--points"),
    ],
)
def test_bad_joint_input_is_one_line(planned, tmp_path, args, names):
    """NaN or 1e300 joints, a short configuration, 0 or 10⁹ points: one line naming the
    argument, rc 1, no file written."""
    out = tmp_path / "m.csv"
    r = run("motion", str(planned), *args, "--out", str(out))
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 1 and len(lines) == 1 and names in lines[0], r.stderr
    assert not out.exists() and not (tmp_path / "m_partner.csv").exists()


def _motion(path) -> tuple[np.ndarray, ...]:
    """(t, q, qd, qdd) of a CSV motion file, read back with numpy."""
    data = np.genfromtxt(path, delimiter=",", names=True)
    cols = [[f"{k}_joint_{j}" for j in range(1, 8)] for k in ("q", "qd", "qdd")]
    return (data["t"], *(np.column_stack([data[c] for c in names]) for names in cols))


def test_time_optimal_keeps_the_position_limits_the_ik_reaches(planned, tmp_path):
    """On this cell the IK holds joint_4 on its lower limit (−2.57 rad, Kinova's URDF) for a
    stretch of the path. A cubic spline through those points rings past the limit; the
    time-optimal law's shape-preserving path does not, so the motion exports to CSV and to
    Kortex through the check, within every limit and at rest at the end."""
    robot = gen3(tool="robotiq_2f85")
    best, _ = opah.PlanResult.from_json(planned).joint_trajectory(time_law="time_optimal")
    q_path = best.info["q_path"]
    # The premise: the IK points touch the limit, and a cubic spline through them (the points
    # are evenly spaced in arc length) goes past it.
    assert q_path[:, 3].min() - robot.lower[3] < 1e-9
    spline = CubicSpline(np.linspace(0.0, 1.0, len(q_path)), q_path, bc_type="clamped")
    assert spline(np.linspace(0.0, 1.0, 20001))[:, 3].min() < robot.lower[3] - 1e-6

    out = tmp_path / "m.csv"
    r = run("motion", str(planned), "--law", "time-optimal", "--out", str(out))
    assert r.returncode == 0, r.stderr
    assert "checked chord (optimal): within the joint limits" in r.stdout
    for name in ("m.csv", "m_partner.csv"):
        t, q, qd, qdd = _motion(tmp_path / name)
        assert (np.diff(t) > 0).all()
        assert ((q >= robot.lower) & (q <= robot.upper)).all()
        assert (np.abs(qd) <= robot.max_velocity).all()
        assert (np.abs(qdd) <= robot.max_acceleration).all()
        assert not qd[-1].any() and not qdd[-1].any()
        # Time-optimal: some joint runs at its velocity or acceleration limit (within 3 %).
        assert (
            max(
                (np.abs(qd) / robot.max_velocity).max(),
                (np.abs(qdd) / robot.max_acceleration).max(),
            )
            > 0.97
        )

    r = run("motion", str(planned), "--format", "kortex", "--out", str(tmp_path / "k.json"))
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("time-optimal joint motion")
    for name in ("k.json", "k_partner.json"):
        check_documented_constraints(*read_back(tmp_path / name))


def test_a_library_export_checks_the_tool_the_motion_was_made_with(planned, tmp_path):
    """The plan's motion records its gripper: exported without robot=, it is checked with the
    gripper's capsules (a margin between the fingers' and the links' numpy minimum is
    refused; the bare arm would pass it), robot=gen3() is refused as the wrong arm, and the
    plan's robot passes a margin below the fingers' minimum."""
    from opah.curve.reference import capsule_segments, segment_point_distance
    from opah.robot import MotionCheckError
    from opah.robot.export import export

    res = opah.PlanResult.from_json(planned)
    tr = res.joint_trajectory()[0]
    assert tr.info["tool"] == Tool.robotiq_2f85().to_dict()
    arm = res.robot()
    pts = tr.info["placement"].apply(np.array([o.at for o in res.scenario.obstacles]))
    seg = np.array([capsule_segments(arm, q) for q in tr.q])  # (m, k, 2, 3)
    radii = np.array([c.radius for c in arm.collision])
    d = np.min(
        [segment_point_distance(seg[:, :, 0], seg[:, :, 1], p) - radii for p in pts], axis=0
    ).min(axis=0)
    is_tool = np.array([c.link.startswith("tool:") for c in arm.collision])
    d_tool, d_links = d[is_tool].min(), d[~is_tool].min()
    assert d_links > d_tool + 0.01  # premise: a margin between them tells the two arms apart
    margin = float(d_tool + 0.005)
    scene = res.scenario.obstacles
    out = tmp_path / "x.csv"
    for robot in (None, arm):
        with pytest.raises(MotionCheckError, match=r"whole arm \(tool: robotiq_2f85\): tool:"):
            export(tr, out, "csv", robot=robot, scene=scene, margin=margin)
    with pytest.raises(MotionCheckError, match=r"^robot: carries no tool, but the trajectory"):
        export(tr, out, "csv", robot=gen3(), scene=scene, margin=margin)
    assert not out.exists()
    text = export(tr, out, "csv", scene=scene, margin=float(d_tool - 0.02))
    assert out.read_text(encoding="utf-8") == text
