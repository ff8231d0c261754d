"""Every script in examples/ runs as a user would run it, in an empty directory, and writes
files that the libraries users read them with can read back."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
SCRIPTS = sorted(p.name for p in EXAMPLES.glob("*.py"))


def run(script: str, cwd: Path) -> str:
    r = subprocess.run(
        [sys.executable, str(EXAMPLES / script)], cwd=cwd, capture_output=True, text=True
    )
    assert r.returncode == 0, f"{script} failed:\n{r.stdout}\n{r.stderr}"
    return r.stdout


def test_every_example_is_listed_here():
    assert SCRIPTS == sorted(
        ["custom_sweep.py", "developable_stl.py", "joint_motion_csv.py", "plan_mesh_obstacle.py"]
    )


def test_plan_mesh_obstacle(tmp_path):
    pytest.importorskip("trimesh")
    out = run("plan_mesh_obstacle.py", tmp_path)
    result = json.loads((tmp_path / "result.json").read_text())
    assert result["status"] == "ok"
    kinds = [o["type"] for o in result["scenario"]["obstacles"]]
    assert "mesh" in kinds, kinds
    assert "status: ok" in out


def test_custom_sweep(tmp_path):
    pytest.importorskip("matplotlib")
    out = run("custom_sweep.py", tmp_path)
    for name in ("sweep.png", "sweep_lengths.png"):
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "curves keep 0.25 from the obstacles" in out and "Best pairs by OP_sum (5 kept)" in out


def test_joint_motion_csv(tmp_path):
    run("joint_motion_csv.py", tmp_path)
    with (tmp_path / "motion.csv").open(newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) > 10
    t = np.array([float(r["t"]) for r in rows])
    assert t[0] == 0.0 and np.all(np.diff(t) > 0)
    assert {f"q_joint_{j}" for j in range(1, 8)} <= set(rows[0])


def test_developable_stl(tmp_path):
    trimesh = pytest.importorskip("trimesh")
    out = run("developable_stl.py", tmp_path)
    mesh = trimesh.load(tmp_path / "developable.stl")
    assert len(mesh.faces) > 100 and mesh.area > 0
    assert "developable = True" in out
