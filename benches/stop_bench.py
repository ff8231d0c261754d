"""How long ``opah plan --workers 2`` takes to exit after SIGTERM, its workers busy.

Each run starts the command on a plan that takes minutes (Example 1, 2×10^6 pairs per
polygon), waits until its two Dask worker processes have used 2 CPU-seconds, sends SIGTERM,
and times until the command's process exits; it then checks the exit code (130), the one
line on stderr and that no worker process is left. The standard: within a second.

    python benches/stop_bench.py [--runs 5]
"""

from __future__ import annotations

import argparse
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time

import psutil


def once(cwd: str) -> float:
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    cmd = [sys.executable, "-m", "opah.cli", "plan", "--samples", "2000000", "--quiet"]
    p = subprocess.Popen(
        [*cmd, "--workers", "2"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=cwd,
        env=env,
    )
    parent = psutil.Process(p.pid)

    def workers():
        return [
            c for c in parent.children(recursive=True) if "dask worker" in " ".join(c.cmdline())
        ]

    deadline = time.monotonic() + 120
    while True:
        if p.poll() is not None or time.monotonic() > deadline:
            p.kill()
            raise SystemExit(f"the plan did not get busy: {p.communicate()}")
        try:
            if sum(w.cpu_times().user for w in workers()) >= 2.0:
                break
        except psutil.Error:
            pass
        time.sleep(0.05)
    started = workers()
    t0 = time.monotonic()
    p.send_signal(signal.SIGTERM)
    p.wait(timeout=60)
    seconds = time.monotonic() - t0
    _, err = p.communicate()
    _, alive = psutil.wait_procs(started, timeout=10)
    ok = p.returncode == 130 and err.strip() == "opah: terminated" and not alive
    if not ok:
        raise SystemExit(f"rc {p.returncode}, stderr {err!r}, workers left: {alive}")
    return seconds


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as cwd:
        times = [once(cwd) for _ in range(a.runs)]
    load = os.getloadavg()[0]
    print(
        f"SIGTERM to exit, opah plan --workers 2: median {statistics.median(times):.2f} s, "
        f"runs {', '.join(f'{t:.2f}' for t in times)} (load {load:.1f}); target ≤ 1 s"
    )


if __name__ == "__main__":
    main()
