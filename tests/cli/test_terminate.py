"""SIGTERM stops ``opah`` like Ctrl-C, and ``--workers``/``--scheduler`` are checked first.

Real processes: the command runs in a child, the signal comes from outside, and what is left
behind (files, worker processes) is looked at afterwards.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from child_signals import stop

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")

# Enough work to be stopped mid-run: Example 1 at 2×10^6 pairs per polygon takes minutes.
BIG = "2000000"


def _spawn(*args, cwd) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path), PYTHONUNBUFFERED="1")
    return subprocess.Popen(
        [sys.executable, "-m", "opah.cli", *map(str, args)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=cwd,
        env=env,
    )


def _cpu_seconds(pid: int) -> float:
    with open(f"/proc/{pid}/stat") as fh:
        fields = fh.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _wait_until(cond, proc, limit=90.0) -> None:
    deadline = time.monotonic() + limit
    while time.monotonic() < deadline:
        assert proc.poll() is None, proc.communicate()
        if cond():
            return
        time.sleep(0.05)
    proc.kill()
    pytest.fail(f"the command did not reach the point to stop it at: {proc.communicate()}")


def _terminate(proc) -> tuple[str, str]:
    out, err, _ = stop(proc, signal.SIGTERM)
    return out, err


def test_sigterm_during_a_parquet_sweep_leaves_no_temporary_file(tmp_path):
    pytest.importorskip("pyarrow")
    proc = _spawn("sweep", "--samples", BIG, "--quiet", "--out", "x.parquet", cwd=tmp_path)

    # Stop it while the rows are being written: the temporary file exists and has grown.
    def writing() -> bool:
        tmp = list(tmp_path.glob(".x.parquet.*.tmp.parquet"))
        return bool(tmp) and tmp[0].stat().st_size > 0

    _wait_until(writing, proc)
    out, err = _terminate(proc)
    assert proc.returncode == 130, (out, err)
    assert err.strip().splitlines() == ["opah: terminated"]
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_sigterm_during_a_plan_writes_nothing(tmp_path):
    proc = _spawn("plan", "--samples", BIG, "--quiet", "--out", "out", cwd=tmp_path)
    _wait_until(lambda: _cpu_seconds(proc.pid) >= 3.0, proc)  # past the imports
    out, err = _terminate(proc)
    assert proc.returncode == 130, (out, err)
    assert err.strip().splitlines() == ["opah: terminated"]
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


def test_sigterm_on_a_local_cluster_stops_its_workers(tmp_path):
    pytest.importorskip("distributed")
    psutil = pytest.importorskip("psutil")
    proc = _spawn("plan", "--samples", BIG, "--quiet", "--workers", "2", cwd=tmp_path)
    parent = psutil.Process(proc.pid)

    # The worker processes (Dask titles them "dask worker [address]"), busy planning.
    def workers():
        return [
            c for c in parent.children(recursive=True) if "dask worker" in " ".join(c.cmdline())
        ]

    def busy() -> bool:
        try:
            return sum(w.cpu_times().user for w in workers()) >= 2.0
        except psutil.Error:
            return False

    _wait_until(busy, proc)
    started = workers()
    assert len(started) == 2
    out, err = _terminate(proc)
    assert proc.returncode == 130, (out, err)
    assert err.strip().splitlines()[-1] == "opah: terminated"
    assert len(err.strip().splitlines()) == 1, err
    _, alive = psutil.wait_procs(started, timeout=10)
    assert alive == [], f"worker processes left running: {alive}"


def _run(*args, cwd) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    return subprocess.run(
        [sys.executable, "-m", "opah.cli", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
        env=env,
        timeout=120,
    )


def test_more_workers_than_cores_is_refused_before_any_process_starts(tmp_path):
    cores = len(os.sched_getaffinity(0))
    r = _run("plan", "--workers", cores + 1, "--quiet", cwd=tmp_path)
    assert r.returncode == 1, r.stderr
    line = r.stderr.strip()
    # Refused by the argument parser, before the scenario is read or a process started.
    assert line.startswith("opah plan: error: argument --workers:"), line
    assert "\n" not in line and f"at most {cores}" in line
    assert r.stdout == ""


@pytest.mark.parametrize(
    ("address", "what"),
    [
        ("garbage", "missing port"),
        ("tcp://host:abc", "tcp://host:8786"),
        ("tcp://:8786", "no host"),
        ("tcp://127.0.0.1:0", "not in 1…65535"),
        ("bogus://127.0.0.1:8786", "unknown protocol 'bogus'"),
    ],
)
def test_bad_scheduler_addresses_are_one_line_usage_errors(tmp_path, address, what):
    pytest.importorskip("distributed")
    r = _run("plan", "--scheduler", address, "--quiet", cwd=tmp_path)
    assert r.returncode == 1, r.stderr
    line = r.stderr.strip()
    assert "\n" not in line and line.startswith("opah: error: --scheduler") and what in line


def test_a_scheduler_that_is_not_there_is_a_one_line_error(tmp_path):
    pytest.importorskip("distributed")
    import socket

    with socket.socket() as s:  # a port nobody listens on: bound, never listening
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
        r = _run("plan", "--scheduler", f"tcp://127.0.0.1:{port}", "--quiet", cwd=tmp_path)
    assert r.returncode == 1, r.stderr
    line = r.stderr.strip()
    assert "\n" not in line and "cannot connect to" in line and str(port) in line


def test_the_help_names_the_cap():
    r = _run("plan", "--help", cwd=Path.cwd())
    assert "at most this machine's cores" in " ".join(r.stdout.split())
