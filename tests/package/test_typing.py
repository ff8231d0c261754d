"""Types are checked: the stubs of the Rust extension match the built module (mypy's
stubtest), and the package passes mypy.

Run in the test suite, not only in ``make lint``, so a change to the binding that forgets its
stub fails where every engineer looks first.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest


def test_core_stubs_match_the_extension():
    pytest.importorskip("mypy")
    r = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "opah._core"], capture_output=True, text=True
    )
    assert r.returncode == 0, r.stdout + r.stderr


def test_package_type_checks():
    # pyproject.toml's [tool.mypy] lists only the untyped dependencies: no opah module is
    # exempt (ignore_errors), and every `# type: ignore` names its error code.
    pytest.importorskip("mypy")
    root = Path(__file__).resolve().parents[2]
    assert "ignore_errors" not in (root / "pyproject.toml").read_text(encoding="utf-8")
    for path in (root / "python" / "opah").rglob("*.py"):
        for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            if "type: ignore" in line:
                assert "type: ignore[" in line, f"{path}:{n}: a bare type: ignore"
    r = subprocess.run(
        [sys.executable, "-m", "mypy", "-p", "opah"], capture_output=True, text=True, cwd=root
    )
    assert r.returncode == 0, r.stdout + r.stderr
