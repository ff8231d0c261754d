"""Atomic file output: every file opah writes appears complete or not at all.

A writer writes to a temporary file in the destination's folder (so the final rename stays
on one file system), flushes and fsyncs it, and ``os.replace``\\ s it over the destination;
on any error the temporary file is removed and the previous file, if any, is untouched. A
full disk or a Ctrl-C half-way therefore never leaves a truncated ``result.json`` in place
of a good one.

:func:`replacing` does the same for several files at once (``result.json`` and
``candidates.csv``): all are written to temporary names first and renamed only when every
one is complete.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path

__all__ = ["atomic_path", "check_target", "probe_folder", "replacing", "write_bytes", "write_text"]


# mkstemp creates files readable by the owner only; the result should have the permissions
# an ordinary open() gives. The umask can only be read by setting it: once, at import.
_UMASK = os.umask(0o022)
os.umask(_UMASK)


def _temp_for(path: Path) -> Path:
    # Keep the extension last: matplotlib and trimesh pick the format from it.
    fd, name = tempfile.mkstemp(
        dir=path.parent, prefix=f".{path.name}.", suffix=f".tmp{path.suffix}"
    )
    try:
        os.fchmod(fd, 0o666 & ~_UMASK)
    except (AttributeError, OSError):  # pragma: no cover - no fchmod on Windows
        pass
    os.close(fd)
    return Path(name)


def _fsync_file(path: Path) -> None:
    with open(path, "rb+") as fh:
        os.fsync(fh.fileno())


def _fsync_dir(folder: Path) -> None:
    # The rename is durable only once the directory entry is; not every OS can open a folder.
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _discard(path: Path) -> None:
    with contextlib.suppress(FileNotFoundError):
        path.unlink()


def probe_folder(folder: Path) -> None:
    """Creates and removes a temporary file in ``folder``: OSError if files cannot be made
    there. Permission bits alone do not tell (root may "write" in /proc, a read-only mount)."""
    fd, name = tempfile.mkstemp(dir=folder, prefix=".opah-probe.")
    os.close(fd)
    _discard(Path(name))


def check_target(path, name: str = "out", suffixes: tuple[str, ...] | None = None) -> Path:
    """``path`` as a Path once a file can be written there, else OpahError naming ``name``.

    Checked before any work: the suffix (one of ``suffixes``, lower case, when given), not a
    folder, an existing folder above it in which a file can really be created.
    """
    from .errors import OpahError

    try:
        p = Path(os.fspath(path))
    except TypeError:
        raise OpahError(f"{name}: expected a file path, got {path!r}") from None
    if suffixes is not None and p.suffix.lower() not in suffixes:
        got = f"not {p.suffix!r}" if p.suffix else "it has no suffix"
        raise OpahError(
            f"{name}: {p}: the file is written as {suffixes[0]}; name it *{suffixes[0]} ({got})"
        )
    if p.is_dir():
        raise OpahError(f"{name}: {p} is a folder, not a file")
    folder = p.parent
    if not folder.is_dir():
        raise OpahError(f"{name}: {p}: the folder {folder} does not exist")
    try:
        probe_folder(folder)
    except OSError as exc:
        raise OpahError(f"{name}: {p}: cannot write in {folder} ({exc.strerror or exc})") from None
    return p


def _named(exc: OSError, staged: list[tuple[Path, Path]]) -> OSError:
    """``exc`` naming the final file instead of its temporary name (or of no file)."""
    finals = [final for tmp, final in staged if str(tmp) == str(exc.filename)]
    if not finals and len(staged) == 1:
        finals = [staged[0][1]]
    if not finals:
        return exc
    new = type(exc)(exc.errno, exc.strerror or str(exc), str(finals[0]))
    return new


@contextlib.contextmanager
def replacing() -> Iterator[Callable[[str | os.PathLike], Path]]:
    """Context manager: ``temp = stage(final)`` gives a temporary path for each final one.

    Write each file to its temporary path inside the block. On a clean exit every temporary
    file is fsynced and renamed over its final path; on an exception all of them are removed
    and no final path changes.
    """
    staged: list[tuple[Path, Path]] = []

    def stage(final) -> Path:
        p = Path(os.fspath(final))
        try:
            tmp = _temp_for(p)
        except OSError as exc:  # not the temporary name: the caller never chose it
            raise type(exc)(exc.errno, exc.strerror or str(exc), str(p)) from None
        staged.append((tmp, p))
        return tmp

    try:
        yield stage
        for tmp, _ in staged:
            _fsync_file(tmp)
    except OSError as exc:  # a full disk: name the file the caller asked for
        for tmp, _ in staged:
            _discard(tmp)
        raise _named(exc, staged) from None
    except BaseException:
        for tmp, _ in staged:
            _discard(tmp)
        raise
    for i, (tmp, final) in enumerate(staged):
        try:
            os.replace(tmp, final)
        except BaseException as exc:
            for t, _ in staged[i:]:
                _discard(t)
            if isinstance(exc, OSError):
                raise _named(exc, staged[i : i + 1]) from None
            raise
    for folder in {final.parent for _, final in staged}:
        _fsync_dir(folder)


@contextlib.contextmanager
def atomic_path(path) -> Iterator[Path]:
    """A temporary path to write; renamed to ``path`` when the block ends without error."""
    with replacing() as stage:
        yield stage(path)


def write_text(path, text: str, encoding: str = "utf-8") -> Path:
    """Writes ``text`` to ``path`` atomically; returns ``path`` as a Path."""
    p = Path(os.fspath(path))
    with atomic_path(p) as tmp:
        tmp.write_text(text, encoding=encoding)
    return p


def write_bytes(path, data: bytes) -> Path:
    """Writes ``data`` to ``path`` atomically; returns ``path`` as a Path."""
    p = Path(os.fspath(path))
    with atomic_path(p) as tmp:
        tmp.write_bytes(data)
    return p
