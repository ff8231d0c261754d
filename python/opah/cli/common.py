"""What every subcommand shares: the progress bar, number formatting, loading a plan result,
checking output paths, and turning errors into one-line messages and exit codes.

Exit codes (also in ``opah --help`` and the README):

* 0 — done;
* 1 — bad input: a usage error (the option is named), a bad scenario or result file (the
  file and the field are named), an unwritable ``--out``, not enough memory;
* 2 — infeasible: the input is fine but no pair of curves clears the obstacles;
* 3 — an internal error (a bug in opah: please report it; ``OPAH_DEBUG=1`` shows the
  traceback);
* 130 — interrupted (Ctrl-C, or SIGTERM: ``opah: terminated``);
* 141 — stdout was closed by its reader (``opah surface … | head``): no message.

Every failure is one line on stderr.
"""

from __future__ import annotations

import argparse
import logging
import os
import sys
import traceback
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from .. import _atomic
from ..errors import Cancelled, OpahError, OpahWarning, UnreachableError

EXIT_OK = 0
EXIT_BAD_INPUT = 1
EXIT_INFEASIBLE = 2
EXIT_INTERNAL = 3
EXIT_INTERRUPTED = 130  # 128 + SIGINT, as shells report it
EXIT_BROKEN_PIPE = 141  # 128 + SIGPIPE: stdout's reader closed it (`| head`), no message

EXIT_CODES_HELP = """exit codes:
  0  success
  1  bad input: a one-line message on stderr names the option, or the file and the field
     (usage errors, scenario and result files, an unwritable --out, not enough memory)
  2  infeasible: no pair of curves clears the obstacles (the result is still written)
  3  internal error: a bug in opah (OPAH_DEBUG=1 shows the traceback)
  130 interrupted (Ctrl-C or SIGTERM)
  141 stdout closed by its reader (e.g. | head): no message"""


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter, argparse.RawDescriptionHelpFormatter):
    """``--help`` shows each option's default, and keeps the exit-code table's line breaks.

    Flags (default False) and options whose default None means "the scenario's value" get no
    "(default: ...)", which would only say "None" or "False".
    """

    def _get_help_string(self, action):
        if action.default is None or action.default is False:
            return action.help
        return super()._get_help_string(action)


VERBOSE_HELP = "log the library's stages to stderr: -v their counts and times, -vv details"


def add_command(sub, name: str, help: str, description: str | None = None):
    """A subcommand parser with the defaults and the exit codes in its ``--help``."""
    p = sub.add_parser(
        name,
        help=help,
        description=description or help[0].upper() + help[1:] + ".",
        epilog=EXIT_CODES_HELP,
        formatter_class=HelpFormatter,
    )
    # After the subcommand too (`opah plan -v`); counted with the one before it.
    p.add_argument(
        "-v", "--verbose", action="count", default=0, dest="verbose_sub", help=VERBOSE_HELP
    )
    return p


class _LogFormat(logging.Formatter):
    """``opah: info: message`` (``-vv`` adds the logger's name: ``[opah.planning.plan]``)."""

    def __init__(self, names: bool):
        super().__init__()
        self.names = names

    def format(self, record: logging.LogRecord) -> str:
        text = f"opah: {record.levelname.lower()}: {record.getMessage()}"
        if self.names:
            text += f" [{record.name}]"
        if record.exc_info:
            text += "\n" + self.formatException(record.exc_info)
        return text


@contextmanager
def log_to_stderr(verbosity: int) -> Iterator[None]:
    """The ``opah`` loggers' records on stderr while the command runs: warnings and errors
    always, INFO with ``-v``, DEBUG with ``-vv``. Other libraries' loggers are left alone.

    The handler is removed afterwards, so the library called in the same process (tests, a
    notebook) logs only where its caller says.
    """
    level = logging.WARNING if verbosity <= 0 else logging.INFO if verbosity == 1 else logging.DEBUG
    logger = logging.getLogger("opah")
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(_LogFormat(names=verbosity >= 2))
    old_level = logger.level
    logger.addHandler(handler)
    logger.setLevel(level)
    try:
        yield
    finally:
        logger.removeHandler(handler)
        logger.setLevel(old_level)


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread by the ``opah`` command's handler: a
    KeyboardInterrupt, so everything that cleans up after Ctrl-C cleans up after it too."""


class UsageError(OpahError):
    """A command-line option is wrong; the message names it."""


class Parser(argparse.ArgumentParser):
    """argparse with one-line usage errors and exit code 1 (2 means "infeasible" here)."""

    def error(self, message: str):
        print(f"{self.prog}: error: {message} (see {self.prog} --help)", file=sys.stderr)
        raise SystemExit(EXIT_BAD_INPUT)


def count(minimum: int = 1, maximum: int | None = None):
    """An argparse type: an integer ≥ ``minimum`` (``1e6`` and ``100_000`` are accepted),
    at most ``maximum`` when given."""

    def parse(text: str) -> int:
        try:
            v = int(text.replace("_", ""))
        except ValueError:
            try:
                f = float(text)
            except ValueError:
                raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
            if not (f == f and abs(f) < 2**53 and f.is_integer()):
                raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
            v = int(f)
        if v < minimum:
            raise argparse.ArgumentTypeError(f"must be ≥ {minimum}, got {v}")
        if maximum is not None and v > maximum:
            raise argparse.ArgumentTypeError(f"must be ≤ {maximum:_}, got {v:_}")
        return v

    parse.__name__ = "integer"
    return parse


def _writable_folder(folder: Path, option: str) -> None:
    # The nearest existing ancestor must be a folder we may create entries in.
    probe = folder
    while not probe.exists():
        if probe.parent == probe:
            break
        probe = probe.parent
    if not probe.is_dir():
        raise UsageError(f"{option} {folder}: {probe} is not a folder")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise UsageError(f"{option} {folder}: cannot write in {probe} (permission denied)")
    try:  # can an entry really be made there (root in /proc, a read-only mount)?
        _atomic.probe_folder(probe)
    except OSError as exc:
        raise UsageError(f"{option} {folder}: cannot write in {probe} ({exc.strerror})") from None


def check_out_dir(path, option: str = "--out", files=()) -> Path:
    """Checks, before any work, that ``path`` can be (or is) a folder holding ``files``."""
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise UsageError(f"{option} {out}: exists and is not a folder")
    _writable_folder(out, option)
    for name in files:
        if (out / name).is_dir():
            raise UsageError(f"{option} {out}: {out / name} is a folder, not a file")
    return out


def check_out_file(path, option: str = "--out", suffixes=None) -> Path:
    """Checks, before any work, that the file ``path`` can be written."""
    out = Path(path)
    if suffixes is not None and out.suffix.lower() not in suffixes:
        raise UsageError(
            f"{option} {out}: unknown file type {out.suffix!r}; expected one of {', '.join(suffixes)}"
        )
    if out.is_dir():
        raise UsageError(f"{option} {out}: is a folder, not a file")
    if out.exists() and not os.access(out, os.W_OK):
        raise UsageError(f"{option} {out}: cannot overwrite it (permission denied)")
    _writable_folder(out.parent, option)
    return out


class Progress:
    """A progress bar on stderr (only when stderr is a terminal), called as
    ``progress(done, total)`` over a sweep's blocks. With ``curves`` (the sweep's total) and
    tqdm installed it shows curves/s and the ETA; otherwise a plain bar."""

    def __init__(self, label: str, enabled: bool, curves: int | None = None):
        self.label = label
        self.enabled = enabled and sys.stderr.isatty()
        self.curves = curves
        self._bar: Any = None  # a tqdm bar once started

    def __call__(self, done: int, total: int):
        if not self.enabled:
            return
        if self.curves and self._tqdm(done, total):
            return
        width = 30
        filled = int(width * done / max(total, 1))
        sys.stderr.write(f"\r{self.label} [{'#' * filled}{'.' * (width - filled)}] {done}/{total}")
        if done == total:
            sys.stderr.write("\n")
        sys.stderr.flush()

    def _tqdm(self, done: int, total: int) -> bool:
        if self._bar is None:
            try:
                from tqdm import tqdm
            except ImportError:
                return False
            self._bar = tqdm(
                total=self.curves,
                desc=self.label,
                unit=" curves",
                unit_scale=True,
                file=sys.stderr,
                dynamic_ncols=True,
            )
        self._bar.update(round((self.curves or 0) * done / max(total, 1)) - self._bar.n)
        if done == total:
            self.close()
        return True

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None


def lam_text(v) -> str:
    return " ".join(f"{x:8.4f}" for x in v)


def trajectories_or_none(result, **options):
    """The pair's joint trajectories for figures and reports (a route's one trajectory over
    its whole path), or None if unreachable."""
    try:
        if result.pair is None and result.route_path is not None:
            return result.path_trajectory(**options)
        return result.joint_trajectory(**options)
    except UnreachableError as exc:
        print(f"opah: note: no joint profiles: {exc}", file=sys.stderr)
        return None


def _one_line(text: object) -> str:
    return " ".join(str(text).split())


def _error(msg: str) -> None:
    print(f"opah: error: {_one_line(msg)}", file=sys.stderr)


def _silence_stdout() -> None:
    # Python would flush stdout again at exit and print "Exception ignored … BrokenPipeError".
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):  # pragma: no cover - stdout without a file descriptor
        pass


def run(func, args) -> int:
    """Runs one subcommand: every failure becomes one line on stderr and an exit code."""
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("default")
            try:
                code = func(args)
                sys.stdout.flush()  # a closed pipe shows here, not at interpreter exit
                return code
            finally:
                # Warnings (a repaired mesh, a clamped cut) as one-line notes, once each.
                seen = set()
                for w in caught:
                    msg = _one_line(w.message)
                    if not issubclass(w.category, OpahWarning):  # a library's: say whose
                        msg = f"{w.category.__name__}: {msg}"
                    if msg not in seen:
                        seen.add(msg)
                        print(f"opah: note: {msg}", file=sys.stderr)
    except (KeyboardInterrupt, Cancelled) as exc:  # Ctrl-C or SIGTERM, or the cancelled call
        print(
            f"opah: {'terminated' if isinstance(exc, Terminated) else 'interrupted'}",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    except MemoryError as exc:
        detail = f" ({exc})" if str(exc) else ""
        _error(
            f"not enough memory{detail}: use fewer samples (--samples) or keep fewer pairs (--keep)"
        )
        return EXIT_BAD_INPUT
    except RecursionError:
        _error("the input is nested too deeply")
        return EXIT_BAD_INPUT
    except OpahError as exc:
        _error(str(exc))
        return EXIT_BAD_INPUT
    except ImportError as exc:  # an optional dependency (an extra) is not installed
        if isinstance(exc, ModuleNotFoundError) and exc.name and str(exc).startswith("No module"):
            msg = f"this command needs the package {exc.name!r}: pip install 'opah[all]'"
        else:
            msg = str(exc)
        _error(msg)
        return EXIT_BAD_INPUT
    except BrokenPipeError:  # `opah surface … | head`: the reader has gone, say nothing
        _silence_stdout()
        return EXIT_BROKEN_PIPE
    except OSError as exc:
        where = f"{exc.filename}: " if getattr(exc, "filename", None) else ""
        _error(f"{where}{exc.strerror or exc}")
        return EXIT_BAD_INPUT
    except Exception as exc:  # a bug: still one line, with the traceback on request
        if os.environ.get("OPAH_DEBUG"):
            traceback.print_exc()
        _error(
            f"internal error ({type(exc).__name__}: {_one_line(exc)}); please report it "
            "(OPAH_DEBUG=1 shows the traceback)"
        )
        return EXIT_INTERNAL
