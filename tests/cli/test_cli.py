"""The opah command: exit codes, tables, files written, and one-line errors."""

from __future__ import annotations

import csv
import json
import subprocess
import sys

import numpy as np

from opah.paper.examples import paper
from opah.scene import Sphere


def run(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "opah.cli", *args], capture_output=True, text=True, cwd=cwd
    )


def test_plan_default_example_writes_files(tmp_path):
    r = run("plan", "--samples", "300", "--out", str(tmp_path / "out"))
    assert r.returncode == 0, r.stderr
    assert (
        "paper example 1" in r.stdout and "Best pair candidates" in r.stdout and "CBC" in r.stdout
    )
    d = json.loads((tmp_path / "out" / "result.json").read_text())
    assert d["status"] == "ok"
    rows = list(csv.DictReader((tmp_path / "out" / "candidates.csv").open()))
    assert len(rows) == len(d["candidates"]["op_sum"])
    assert float(rows[0]["op_sum"]) == d["candidates"]["op_sum"][0]


def test_plan_json_output():
    r = run("plan", "--samples", "100", "--json", "--quiet")
    assert r.returncode == 0
    assert json.loads(r.stdout)["opah_result"] == 1


def test_infeasible_exits_2(tmp_path):
    sc = paper(1)
    sc = sc.replace(
        obstacles=[*sc.obstacles, Sphere(0.5 * (sc.start + sc.goal), sc.chord / 2 - 0.2)]
    )
    p = sc.to_file(tmp_path / "wall.toml")
    r = run("plan", str(p), "--samples", "50")
    assert r.returncode == 2
    assert "infeasible" in r.stdout and "sphere" in r.stdout


def test_bad_scenario_exits_1_with_one_line(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("start = [0, 0, 0]\ngoal = [1, 1, 1]\nweights = [0.5, 0.5, 0.5, 0]\n")
    r = run("plan", str(p))
    assert r.returncode == 1
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and str(p) in lines[0] and "weights" in lines[0]
    r = run("check", str(tmp_path / "missing.toml"))
    assert r.returncode == 1 and "missing.toml" in r.stderr


def test_check_summarises(tmp_path):
    p = paper(3).to_file(tmp_path / "ex3.toml")
    r = run("check", str(p))
    assert r.returncode == 0 and "20 point" in r.stdout and "10 (rows)" in r.stdout


def test_reproduce_prints_the_paper_lengths():
    r = run("reproduce")
    assert r.returncode == 0
    out = r.stdout
    assert "Table V does not belong to Example 3" in out and "OP values cannot be reproduced" in out
    # Every printed row of Tables I–IV and VI within 1e-4 of the paper, except the rows the
    # test of the paper lengths lists as known mismatches (at most 3e-4).
    diffs = []
    table = None
    for line in out.splitlines():
        if line.startswith("Table "):
            table = line.split()[1]
        parts = line.split()
        if table and table != "V" and parts and parts[0].startswith("r_") and len(parts) >= 7:
            diffs.append(float(parts[6]))
    assert len(diffs) >= 50
    diffs = np.abs(diffs)
    assert np.sum(diffs > 1e-4) <= 5 and diffs.max() < 3e-4


def test_surface_command(tmp_path):
    out = tmp_path / "o"
    assert run("plan", "--samples", "200", "--out", str(out)).returncode == 0
    r = run("surface", str(out / "result.json"), "--out", str(tmp_path / "s.obj"))
    assert r.returncode == 0, r.stderr
    assert "developable: no" in r.stdout and (tmp_path / "s.obj").exists()
    r = run("surface", str(out / "result.json"), "--developable")
    assert r.returncode == 0 and "developable: yes" in r.stdout


def test_figures_and_report_commands(tmp_path):
    r = run(
        "figures",
        "--example",
        "2",
        "--samples",
        "200",
        "--out",
        str(tmp_path / "figs"),
        "--format",
        "svg",
    )
    assert r.returncode == 0, r.stderr
    written = [p for p in (tmp_path / "figs").iterdir() if p.suffix == ".svg"]
    assert len(written) >= 10 and any("fig17" in p.name for p in written)
    out = tmp_path / "o"
    assert run("plan", "--samples", "200", "--out", str(out), "--quiet").returncode == 0
    r = run("report", str(out / "result.json"), "--out", str(tmp_path / "r.html"))
    assert r.returncode == 0, r.stderr
    html = (tmp_path / "r.html").read_text()
    assert "<script src=" not in html and "plotly" in html.lower()


def test_motion_command_writes_both_trajectories(tmp_path):
    out = tmp_path / "o"
    assert run("plan", "--samples", "200", "--out", str(out), "--quiet").returncode == 0
    # Example 1's arm enters a point obstacle: refused by the export check, written unchecked.
    args = (
        "motion",
        str(out / "result.json"),
        "--out",
        str(tmp_path / "traj.csv"),
        "--points",
        "60",
    )
    r = run(*args)
    assert r.returncode == 1 and "bracelet_link enters" in r.stderr
    r = run(*args, "--unchecked")
    assert r.returncode == 0, r.stderr
    assert "(optimal)" in r.stdout and "(its pair)" in r.stdout
    for name in ("traj.csv", "traj_partner.csv"):
        rows = list(csv.DictReader((tmp_path / name).open()))
        assert len(rows) > 10 and "t" in rows[0]
        t = [float(x["t"]) for x in rows]
        assert t == sorted(t)


def test_plan_arm_clearance_explains_each_candidate(tmp_path):
    r = run(
        "plan",
        "--samples",
        "300",
        "--seed",
        "0",
        "--quiet",
        "--arm-clearance",
        "0.01",
        "--arm-candidates",
        "2",
        "--out",
        str(tmp_path / "out"),
    )
    # The paper's Example 1 passes within 5 mm of point obstacles: the wrist cannot keep 1 cm.
    assert r.returncode == 2, r.stderr
    assert "Whole arm (margin 10.0 mm): no row keeps it, 2 candidate(s) tried" in r.stdout
    d = json.loads((tmp_path / "out" / "result.json").read_text())
    arm = d["settings"]["arm_clearance"]
    assert arm["margin"] == 0.01 and len(arm["attempts"]) == 2
    assert all(a["status"] == "collides" for a in arm["attempts"])
    # The reason quotes each failing link's measured distance, as stored per link.
    first = arm["attempts"][0]
    bad = min((lc for lc in first["links"] if lc["valid"] is False), key=lambda lc: lc["time"])
    assert f"{bad['distance'] * 1e3:.1f} mm" in first["reason"]


def test_plan_arm_clearance_bad_values():
    for value in ("nan", "-0.01", "inf", "1e9", "abc"):
        r = run("plan", "--arm-clearance", value)
        assert r.returncode == 1 and "--arm-clearance" in r.stderr, (value, r.stderr)
        assert len(r.stderr.strip().splitlines()) == 1
    r = run("plan", "--arm-candidates", "3")
    assert r.returncode == 1 and "needs --arm-clearance" in r.stderr


def test_plan_arm_clearance_with_the_gripper():
    r = run(
        "plan",
        "--samples",
        "300",
        "--seed",
        "0",
        "--quiet",
        "--arm-clearance",
        "0",
        "--arm-candidates",
        "1",
        "--tool",
        "robotiq_2f85",
    )
    # The gripper's fingers, not the flange, reach the paper's point obstacles.
    assert r.returncode == 2, r.stderr
    assert "tool:robotiq_2f85:" in r.stdout and " enters obstacles[" in r.stdout
    r = run("plan", "--tool", "robotiq_2f85")
    assert r.returncode == 1 and "needs --arm-clearance" in r.stderr
