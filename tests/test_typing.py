"""The type stubs of the Rust extension match the built module (mypy's stubtest).

Run in the test suite, not only in ``make lint``, so a change to the binding that forgets its
stub fails where every engineer looks first.
"""

from __future__ import annotations

import subprocess
import sys

import pytest


def test_core_stubs_match_the_extension():
    pytest.importorskip("mypy")
    r = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "opah._core"], capture_output=True, text=True
    )
    assert r.returncode == 0, r.stdout + r.stderr
