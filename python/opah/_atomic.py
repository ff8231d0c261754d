"""Writing files atomically: a temporary file in the same folder, renamed at the end.

Readers never see a half-written file, and an interrupted write (Ctrl-C, a crash) leaves
no file behind, only the previous one if there was one.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def atomic_path(path):
    """Yields a temporary path next to ``path``; renamed onto ``path`` if the block succeeds."""
    p = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".part", dir=p.parent or ".")
    os.close(fd)
    os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give the file the usual mode
    try:
        yield Path(tmp)
        os.replace(tmp, p)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


@contextlib.contextmanager
def atomic_writer(path, mode: str = "w", encoding: str | None = "utf-8"):
    """An open file whose contents replace ``path`` only when the block succeeds."""
    with atomic_path(path) as tmp:
        kw = {} if "b" in mode else {"encoding": encoding}
        with open(tmp, mode, **kw) as fh:
            yield fh


def write_text(path, text: str) -> Path:
    with atomic_writer(path) as fh:
        fh.write(text)
    return Path(path)
