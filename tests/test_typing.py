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
    # pyproject.toml's [tool.mypy] lists the untyped dependencies and the modules not yet clean.
    pytest.importorskip("mypy")
    root = Path(__file__).resolve().parents[1]
    r = subprocess.run(
        [sys.executable, "-m", "mypy", "-p", "opah"], capture_output=True, text=True, cwd=root
    )
    assert r.returncode == 0, r.stdout + r.stderr
