"""What every subcommand shares: the progress bar, number formatting, loading a plan result,
and turning errors into one-line messages and exit codes.

Exit codes: 0 ok, 2 infeasible (no pair of curves clears the obstacles), 1 bad input (a
one-line message naming the file and the field).
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from ..errors import OpahError, UnreachableError

EXIT_OK = 0
EXIT_BAD_INPUT = 1
EXIT_INFEASIBLE = 2
EXIT_INTERRUPTED = 130  # 128 + SIGINT, as shells report it

EXIT_CODES_HELP = """exit codes:
  0  success
  1  bad input: a one-line message on stderr names the file, argument or field
  2  infeasible: no pair of curves clears the obstacles (the result is still written)
  130  interrupted (Ctrl-C): the run stopped, no output file was written"""


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter, argparse.RawDescriptionHelpFormatter):
    """``--help`` shows each option's default, and keeps the exit-code table's line breaks.

    Flags (default False) and options whose default None means "the scenario's value" get no
    "(default: ...)", which would only say "None" or "False".
    """

    def _get_help_string(self, action):
        if action.default is None or action.default is False:
            return action.help
        return super()._get_help_string(action)


def add_command(sub, name: str, help: str, description: str | None = None):
    """A subcommand parser with the defaults and the exit codes in its ``--help``."""
    return sub.add_parser(
        name,
        help=help,
        description=description or help[0].upper() + help[1:] + ".",
        epilog=EXIT_CODES_HELP,
        formatter_class=HelpFormatter,
    )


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
    """The pair's joint trajectories for figures and reports, or None if unreachable."""
    try:
        return result.joint_trajectory(**options)
    except UnreachableError as exc:
        print(f"opah: note: no joint profiles: {exc}", file=sys.stderr)
        return None


def run(func, args) -> int:
    """Runs one subcommand; an error of the input becomes one line on stderr and exit 1."""
    try:
        return func(args)
    except KeyboardInterrupt:
        print("opah: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except OpahError as exc:
        print(f"opah: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except ImportError as exc:  # an optional dependency (an extra) is not installed
        if isinstance(exc, ModuleNotFoundError) and exc.name and str(exc).startswith("No module"):
            msg = f"this command needs the package {exc.name!r}: pip install 'opah[all]'"
        else:
            msg = str(exc)
        print(f"opah: error: {msg}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as exc:
        print(f"opah: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
