"""``opah motion`` checks every motion it writes (its law, points, tool and ``--from`` move):
the Gen3's joint limits and the whole arm's certified clearance from the plan's scene. A
failure is one line, rc 1, and no file; ``--unchecked`` writes it with a warning. ``opah
report`` takes the same tool options as ``plan`` and ``motion``.

References: the numpy forward kinematics of ``opah.curve.reference`` and numpy point–segment
distances on the written file, and the Gen3's limit table.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys

import numpy as np
import pytest

import opah
from opah.curve.reference import capsule_segments, segment_point_distance
from opah.robot import gen3

# Point obstacles well away from the arm: the whole-arm stage finds a clear candidate.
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


def run(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "opah.cli", *args], capture_output=True, text=True, cwd=cwd
    )


@pytest.fixture(scope="module")
def paper_plan(tmp_path_factory):
    d = tmp_path_factory.mktemp("paper")
    assert run("plan", "--samples", "200", "--out", str(d), "--quiet").returncode == 0
    return d


@pytest.fixture(scope="module")
def cell_plan(tmp_path_factory):
    d = tmp_path_factory.mktemp("cell")
    (d / "cell.json").write_text(json.dumps(CELL), encoding="utf-8")
    r = run(
        "plan", str(d / "cell.json"), "--samples", "300", "--arm-clearance", "0",
        "--tool", "robotiq_2f85", "--out", str(d / "plan"), "--quiet",
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    return d / "plan" / "result.json"


def _files(folder):
    return sorted(p.name for p in folder.iterdir())


@pytest.mark.parametrize("fmt", ["csv", "ros2"])
def test_a_colliding_motion_is_refused_and_the_opt_out_writes_it(paper_plan, tmp_path, fmt):
    res = str(paper_plan / "result.json")
    out = tmp_path / f"m.{fmt}"
    r = run("motion", res, "--format", fmt, "--out", str(out))
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 1 and len(lines) == 1, r.stderr
    assert "nothing written: whole arm (tool: no tool): bracelet_link enters obstacles[" in lines[0]
    assert "at t = " in lines[0] and "--arm-clearance" in lines[0] and "--unchecked" in lines[0]
    assert _files(tmp_path) == []
    r = run("motion", res, "--format", fmt, "--out", str(out), "--unchecked")
    assert r.returncode == 0, r.stderr
    assert r.stderr.startswith("opah: warning: --unchecked:") and "checked r_" not in r.stdout
    assert _files(tmp_path) == sorted([out.name, f"m_partner.{fmt}"])


def test_the_refused_motion_really_collides(paper_plan, tmp_path):
    """The written (unchecked) samples put the bracelet's capsule 2.5 cm inside a point
    obstacle, and the refusal quotes that depth (the deepest, not the first found)."""
    res = paper_plan / "result.json"
    out = tmp_path / "m.csv"
    refused = run("motion", str(res), "--out", str(out)).stderr
    assert run("motion", str(res), "--out", str(out), "--unchecked").returncode == 0
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    q = data[:, 1:8]
    result = opah.PlanResult.from_json(res)
    robot = gen3()
    best, _ = result.joint_trajectory()
    pts = best.info["placement"].apply(np.array([o.at for o in result.scenario.obstacles]))
    seg = np.array([capsule_segments(robot, qi) for qi in q])
    radii = np.array([c.radius for c in robot.collision])
    k = [c.link for c in robot.collision].index("bracelet_link")
    d = np.array([segment_point_distance(seg[:, k, 0], seg[:, k, 1], p) for p in pts])
    d -= radii[k]
    worst, ob = -d.min(), int(np.unravel_index(d.argmin(), d.shape)[0])
    assert worst > 0.02
    m = re.search(r"bracelet_link enters obstacles\[(\d+)\] by ([0-9.]+) mm", refused)
    assert m is not None, refused
    # The check measures the same samples (and points between them on the exact joint
    # segments, never shallower): the quote is numpy's depth, rounded down to 0.1 mm, to
    # the sampling (1000 samples) and within the certified bound.
    assert int(m.group(1)) == ob
    assert worst * 1e3 - 0.1 <= float(m.group(2)) <= worst * 1e3 + 0.5
    bound = float(re.search(r"certified ≤ ([0-9.]+) mm", refused).group(1))
    assert bound >= worst * 1e3


def test_a_joint_limit_violation_is_refused_and_the_opt_out_writes_it(cell_plan, tmp_path):
    # --max-accel 9 rad/s² on every joint: above the Gen3's 4.94 rad/s² on joints 1–4.
    out = tmp_path / "m.csv"
    r = run("motion", str(cell_plan), "--max-accel", "9", "--out", str(out))
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 1 and len(lines) == 1, r.stderr
    assert "acceleration limit of joint_1 (4.94 rad/s²) broken at t = " in lines[0]
    assert "over by" in lines[0] and "--max-accel" in lines[0] and "--unchecked" in lines[0]
    assert _files(tmp_path) == []
    r = run("motion", str(cell_plan), "--max-accel", "9", "--out", str(out), "--unchecked")
    assert r.returncode == 0, r.stderr
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    qdd = data[:, 15:22]
    assert np.abs(qdd[:, 0]).max() > 4.94 + 1.0  # what the check refused, as written


def test_a_clear_motion_is_written_with_what_was_proved(cell_plan, tmp_path):
    out = tmp_path / "m.csv"
    r = run("motion", str(cell_plan), "--points", "60", "--out", str(out))
    assert r.returncode == 0, r.stderr
    assert r.stdout.count("within the joint limits, every link proved ≥") == 2
    # Every written sample keeps the gripper and the links out of the points (numpy FK).
    robot = gen3(tool="robotiq_2f85")
    q = np.loadtxt(out, delimiter=",", skiprows=1)[:, 1:8]
    seg = np.array([capsule_segments(robot, qi) for qi in q])
    radii = np.array([c.radius for c in robot.collision])
    for ob in CELL["obstacles"]:
        d = segment_point_distance(seg[:, :, 0], seg[:, :, 1], np.array(ob["at"])) - radii
        assert d.min() > 0


def test_the_tool_options_are_one_definition():
    from opah.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    seen = []
    for name in ("plan", "motion", "report"):
        acts = {a.dest: a for a in sub.choices[name]._actions}
        seen.append(
            [
                (acts[d].option_strings, acts[d].choices, acts[d].type)
                for d in ("tool", "tool_axis", "tool_axis_tolerance_deg", "tool_axis_tolerance")
            ]
        )
    assert seen[0] == seen[1] == seen[2]


def test_report_takes_the_tool_options(cell_plan, tmp_path):
    out = tmp_path / "r.html"
    r = run("report", str(cell_plan), "--tool", "none", "--out", str(out))
    assert r.returncode == 0, r.stderr
    page = out.read_text(encoding="utf-8")
    assert "tool:robotiq_2f85" not in page  # the bare flange: no gripper capsules checked
    r = run("report", str(cell_plan), "--tool", "robotiq_2f85", "--out", str(out))
    assert r.returncode == 0 and "tool:robotiq_2f85:left_finger" in out.read_text("utf-8")
    r = run("report", str(cell_plan), "--tool-axis", "none", "--out", str(out))
    assert r.returncode == 0, r.stderr


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (["--tool-axis", "1,0,0", "--tool-axis-tolerance", "2"],
         "--tool-axis-tolerance: the unit is ambiguous: write --tool-axis-tolerance-deg DEG"),
        (["--tool-axis-tolerance-deg", "2"], "--tool-axis-tolerance-deg: needs --tool-axis"),
        (["--tool", "robotiq_3f"], "--tool: invalid choice"),
    ],
)  # fmt: skip
@pytest.mark.parametrize("cmd", ["motion", "report"])
def test_bad_tool_options_are_one_line(cell_plan, tmp_path, cmd, args, match):
    out = tmp_path / ("r.html" if cmd == "report" else "m.csv")
    r = run(cmd, str(cell_plan), *args, "--out", str(out))
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 1 and len(lines) == 1 and match in lines[0], r.stderr
    assert _files(tmp_path) == []
