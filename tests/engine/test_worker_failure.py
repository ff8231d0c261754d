"""Workers started by hand: one killed mid-plan, and a plan stopped by SIGTERM.

Real components, started as a user would: ``dask scheduler`` and two ``dask worker``
processes on 127.0.0.1 (``--no-nanny``, so the PID is the worker itself and nothing restarts
it), ``opah plan --scheduler`` in another process.

* SIGKILL for one worker once it is busy: Dask reruns the lost worker's tasks on the other;
  the draws depend only on (seed, polygon, block) and the merges are exact, so the result
  cannot tell.
* SIGTERM for the plan: it stops as on Ctrl-C (one line, exit 130), and the workers, which
  keep running for the next command, stop working on it.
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

from child_signals import stop

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="POSIX processes")

SAMPLES = "600000"  # Example 1: 1.2×10^7 curves, several seconds on two 1-thread workers
BIG = "2000000"  # minutes of work: stopped long before its end
PLAN = [sys.executable, "-m", "opah.cli", "plan", "--quiet"]


def _env() -> dict:
    return dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path), PYTHONUNBUFFERED="1")


def _dask(*args, log) -> subprocess.Popen:
    exe = shutil.which("dask", path=os.path.dirname(sys.executable)) or shutil.which("dask")
    if exe is None:
        pytest.skip("the dask command is not installed")
    return subprocess.Popen([exe, *args], stdout=log, stderr=subprocess.STDOUT, env=_env())


def _plan(samples: str, *args: str, cwd) -> subprocess.Popen:
    return subprocess.Popen(
        [*PLAN, "--samples", samples, *args],
        cwd=cwd,
        env=_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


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


@pytest.fixture
def workers_by_hand(tmp_path):
    """(scheduler address, the two worker processes, the log's path): ``dask scheduler`` and
    two ``dask worker`` processes on 127.0.0.1, stopped at the end."""
    pytest.importorskip("distributed")
    sched_file = tmp_path / "scheduler.json"
    log = open(tmp_path / "dask.log", "w")  # closed at the end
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
        yield address, workers, tmp_path / "dask.log"
        log.flush()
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


def test_killing_a_worker_mid_plan_changes_nothing(tmp_path, workers_by_hand):
    address, workers, log = workers_by_hand
    procs = []
    try:
        plan = _plan(SAMPLES, "--out", "remote", "--scheduler", address, cwd=tmp_path)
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
        seen = log.read_text()  # the scheduler's account, as it happened
        assert "Remove worker" in seen, seen
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
                p.wait()

    local = _plan(SAMPLES, "--out", "local", cwd=tmp_path)
    _, err = local.communicate(timeout=600)
    assert local.returncode == 0, err
    assert _result(tmp_path / "remote") == _result(tmp_path / "local")


def test_sigterm_stops_a_plan_on_workers_by_hand_and_frees_them(tmp_path, workers_by_hand):
    address, workers, _ = workers_by_hand
    plan = _plan(BIG, "--out", "stopped", "--scheduler", address, cwd=tmp_path)
    try:
        start = [_cpu_seconds(w.pid) for w in workers]
        _wait(
            lambda: (
                min(_cpu_seconds(w.pid) - s for w, s in zip(workers, start, strict=True)) >= 1.0
            ),
            "both workers to be busy",
        )
        assert plan.poll() is None, "the plan finished before it could be stopped"
        _, err, took = stop(plan, signal.SIGTERM)
    finally:
        if plan.poll() is None:
            plan.kill()
            plan.wait()
    assert plan.returncode == 130, err
    assert err.strip().splitlines() == ["opah: terminated"], err
    assert not (tmp_path / "stopped").exists()
    assert took < 10, took  # benches/stop_bench.py times the stop; this only bounds it
    # The workers are still there, and their running tasks stopped (the sweep's cancel token):
    # over the next second they do next to nothing.
    time.sleep(0.5)
    before = [_cpu_seconds(w.pid) for w in workers]
    time.sleep(1.0)
    assert all(w.poll() is None for w in workers)
    used = [_cpu_seconds(w.pid) - b for w, b in zip(workers, before, strict=True)]
    assert max(used) < 0.3, used
