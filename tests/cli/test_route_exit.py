"""``opah plan`` on a scene the route stage plans ends quietly: nothing after its own lines on
stderr (OMPL's bindings print a page of "leaked instance" lines when the interpreter's final
garbage collection is skipped)."""

from __future__ import annotations

import subprocess
import sys
from importlib import resources

import pytest

pytest.importorskip("ompl")

WALL = resources.files("opah").joinpath("data", "scenes", "wall_hole.toml")


def test_a_route_plan_prints_no_binding_leak_report(tmp_path):
    r = subprocess.run(
        [sys.executable, "-m", "opah.cli", "plan", str(WALL), "--out", str(tmp_path / "o")],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    assert "segments" in r.stdout or "segment" in r.stdout
    assert "leaked" not in r.stderr, r.stderr[-2000:]
