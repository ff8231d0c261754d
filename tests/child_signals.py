"""Signal set-up for the child processes tests start (importable from any test package)."""

from __future__ import annotations

import signal
import subprocess
import time


def default_sigint() -> None:
    """``preexec_fn`` for a child that a test sends SIGINT: Ctrl-C at a terminal always has the
    default disposition, but a suite started in the background (``nohup``, ``&``) inherits SIGINT
    ignored, and Python then installs no KeyboardInterrupt handler in the child."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def stop(proc: subprocess.Popen, signum: int, timeout: float = 60) -> tuple[str, str, float]:
    """(stdout, stderr, seconds from the signal to the exit) of ``proc`` sent ``signum``;
    killed if it has not exited when the wait ends (a failed test leaves no process)."""
    t0 = time.monotonic()
    proc.send_signal(signum)
    try:
        out, err = proc.communicate(timeout=timeout)
        return out, err, time.monotonic() - t0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
