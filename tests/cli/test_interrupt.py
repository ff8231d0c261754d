"""Ctrl-C: a running plan stops within a second or two, exits 130, and writes nothing."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

from child_signals import default_sigint, stop


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_sigint_stops_a_big_plan_quickly_and_leaves_no_file(tmp_path):
    out = tmp_path / "out"
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "opah.cli",
            "plan",
            "--samples",
            "10000000",
            "--out",
            str(out),
            "--quiet",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        preexec_fn=default_sigint,
    )
    try:
        # Let it get past the imports and into the sweep (10^8 curves: minutes of work).
        time.sleep(6.0)
        assert proc.poll() is None, proc.communicate()
        _, err, elapsed = stop(proc, signal.SIGINT, timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 130, err
    assert err.strip().splitlines() == ["opah: interrupted"]
    assert elapsed < 2.0, f"took {elapsed:.2f} s to stop"
    assert not out.exists() or list(out.iterdir()) == []
