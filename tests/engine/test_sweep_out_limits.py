"""``opah sweep --out`` when the file cannot be written in full: a file-size limit
(RLIMIT_FSIZE, the kernel's EFBIG, as a full disk's ENOSPC) hit while pyarrow opens the file
or while it writes rows. One line naming the file the user gave, exit 1, nothing left behind."""

from __future__ import annotations

import resource
import signal
import subprocess
import sys

import pytest

from opah.paper.examples import paper


def _limited(nbytes: int):
    def limit():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # the write fails with EFBIG instead
        resource.setrlimit(resource.RLIMIT_FSIZE, (nbytes, nbytes))

    return limit


@pytest.mark.parametrize("nbytes", [2, 3000])
def test_a_sweep_file_that_does_not_fit_names_the_file_and_leaves_nothing(tmp_path, nbytes):
    paper(1, samples=400).to_file(tmp_path / "s.json")
    out = tmp_path / "out" / "s.parquet"
    out.parent.mkdir()
    r = subprocess.run(
        [sys.executable, "-m", "opah", "sweep", str(tmp_path / "s.json"), "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
        preexec_fn=_limited(nbytes),
    )
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 1 and len(lines) == 1, r.stderr
    assert lines[0].startswith(f"opah: error: {out}: ") and "File too large" in lines[0]
    assert list(out.parent.iterdir()) == []
