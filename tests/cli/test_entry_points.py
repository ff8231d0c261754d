"""How opah is started: ``python -m opah``, ``--version`` from the one version source, ``--help``."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import opah

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[2]


def run(*args):
    return subprocess.run([sys.executable, *args], capture_output=True, text=True)


def test_version_has_one_source():
    # The version is written once, in the Cargo workspace; pyproject declares it dynamic.
    cargo = ROOT / "Cargo.toml"
    if not cargo.exists():
        pytest.skip("not run from a source checkout")
    want = tomllib.loads(cargo.read_text())["workspace"]["package"]["version"]
    assert opah.__version__ == want
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert "version" not in project and "version" in project["dynamic"]
    for entry in (["-m", "opah"], ["-m", "opah.cli"]):
        r = run(*entry, "--version")
        assert r.returncode == 0, r.stderr
        assert r.stdout.strip() == f"opah {want}"


def test_help_shows_defaults_and_exit_codes():
    r = run("-m", "opah", "plan", "--help")
    assert r.returncode == 0, r.stderr
    assert "(default: 1000)" in r.stdout  # --keep
    assert "exit codes:" in r.stdout and "2  infeasible" in r.stdout
    r = run("-m", "opah", "--help")
    assert "exit codes:" in r.stdout and "--version" in r.stdout
