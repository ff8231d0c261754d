"""A Dask worker killed mid-plan: the plan still finishes, bitwise the in-process one.

Real components, started as a user would: ``dask scheduler`` and two ``dask worker``
processes on 127.0.0.1 (``--no-nanny``, so the PID is the worker itself and nothing restarts
it), ``opah plan --scheduler`` in a third process, and SIGKILL for one worker once it is
busy. Dask reruns the lost worker's tasks on the other; the draws depend only on (seed,
polygon, block) and the merges are exact, so the result cannot tell.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time

import pytest

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="POSIX processes")

SAMPLES = "600000"  # Example 1: 1.2×10^7 curves, several seconds on two 1-thread workers
PLAN = [sys.executable, "-m", "opah.cli", "plan", "--samples", SAMPLES, "--quiet"]


def _env() -> dict:
    return dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path), PYTHONUNBUFFERED="1")


def _dask(*args, log) -> subprocess.Popen:
    exe = shutil.which("dask", path=os.path.dirname(sys.executable)) or shutil.which("dask")
    if exe is None:
        pytest.skip("the dask command is not installed")
    return subprocess.Popen([exe, *args], stdout=log, stderr=subprocess.STDOUT, env=_env())


def _cpu_seconds(pid: int) -> float:
    with open(f"/proc/{pid}/stat") as fh:
        fields = fh.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _wait(cond, what: str, limit: float = 90.0) -> None:
    deadline = time.monotonic() + limit
    while time.monotonic() < deadline:
        if cond():
            return
        time.sleep(0.05)
    pytest.fail(f"timed out waiting for {what}")


def _result(folder) -> dict:
    d = json.loads((folder / "result.json").read_text())
    d.pop("timings")  # how it ran, not what it found
    d["settings"].pop("evaluated_pairs")
    return d


def test_killing_a_worker_mid_plan_changes_nothing(tmp_path):
    pytest.importorskip("distributed")
    sched_file = tmp_path / "scheduler.json"
    log = open(tmp_path / "dask.log", "w")  # closed in finally
    procs = []
    try:
        procs.append(
            _dask(
                "scheduler",
                "--host",
                "127.0.0.1",
                "--port",
                "0",
                "--no-dashboard",
                "--scheduler-file",
                str(sched_file),
                log=log,
            )
        )
        _wait(lambda: sched_file.exists() and sched_file.stat().st_size > 0, "the scheduler")
        address = json.loads(sched_file.read_text())["address"]
        workers = [
            _dask(
                "worker",
                address,
                "--nthreads",
                "1",
                "--no-nanny",
                "--no-dashboard",
                "--host",
                "127.0.0.1",
                log=log,
            )
            for _ in range(2)
        ]
        procs += workers

        from distributed import Client

        with Client(address, timeout=30) as client:
            client.wait_for_workers(2, timeout=60)

        plan = subprocess.Popen(
            [*PLAN, "--out", "remote", "--scheduler", address],
            cwd=tmp_path,
            env=_env(),
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        procs.append(plan)
        victim = workers[0]
        start = _cpu_seconds(victim.pid)
        # Once the victim has worked a second on the plan, part of the plan is done and part
        # is running or queued on it.
        _wait(lambda: _cpu_seconds(victim.pid) - start >= 1.0, "the worker to be busy")
        assert plan.poll() is None, "the plan finished before the worker could be killed"
        victim.send_signal(signal.SIGKILL)
        victim.wait(timeout=10)
        _, err = plan.communicate(timeout=600)
        assert plan.returncode == 0, err
        assert workers[1].poll() is None  # the other worker did the rest
        log.flush()
        seen = (tmp_path / "dask.log").read_text()  # the scheduler's account, as it happened
        assert "Remove worker" in seen, seen
    finally:
        for p in reversed(procs):
            if p.poll() is None:
                p.terminate()
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        log.close()

    local = subprocess.run(
        [*PLAN, "--out", "local"],
        cwd=tmp_path,
        env=_env(),
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert local.returncode == 0, local.stderr
    assert _result(tmp_path / "remote") == _result(tmp_path / "local")
