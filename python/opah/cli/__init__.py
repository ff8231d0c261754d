"""The ``opah`` command line. ``opah plan`` with no arguments plans the paper's Example 1.

One module per subcommand (``plan``, ``sweep``, ``reproduce``, ``check``, ``surface``, ``motion``,
``figures``, ``report``), each with ``add_parser(sub)`` and ``run(args)``; what they share
(progress bar, number formatting, error → exit code) is in :mod:`opah.cli.common`.

Exit codes: 0 ok, 1 bad input (usage errors included; a one-line message naming the option,
or the file and the field), 2 infeasible (no pair of curves clears the obstacles), 3 an
internal error, 130 interrupted (Ctrl-C or SIGTERM); see :mod:`opah.cli.common`.
"""

from __future__ import annotations

import argparse
import atexit
import gc
import importlib
import signal
import sys
from typing import TYPE_CHECKING

from .common import (
    EXIT_CODES_HELP,
    EXIT_INTERRUPTED,
    VERBOSE_HELP,
    HelpFormatter,
    Parser,
    Terminated,
    log_to_stderr,
    run,
)

# `format_plan` stays reachable as `opah.cli.format_plan` (lazily, see __getattr__) but is
# documented where it lives, in opah.cli.plan: the API docs cannot resolve lazy names.
__all__ = ["build_parser", "main"]

# In the order `opah --help` lists them. They are imported by build_parser, not here: they
# bring numpy, scipy and the core, which take seconds on a loaded machine, and a Ctrl-C in
# that time must be caught by main() like any other (one line, exit 130).
if TYPE_CHECKING:
    from .plan import format_plan as format_plan

_SUBCOMMANDS = ("plan", "sweep", "reproduce", "check", "surface", "motion", "figures", "report")


def __getattr__(name: str):
    if name == "format_plan":
        from .plan import format_plan

        return format_plan
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def build_parser() -> argparse.ArgumentParser:
    from .._core import __version__

    ap = Parser(
        prog="opah",
        description="Optimal end-effector paths (OPA-H) with Bézier curves with three shape parameters.",
        epilog=EXIT_CODES_HELP,
        formatter_class=HelpFormatter,
    )
    ap.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    ap.add_argument("-v", "--verbose", action="count", default=0, help=VERBOSE_HELP)
    sub = ap.add_subparsers(dest="command", required=True)
    for name in _SUBCOMMANDS:
        importlib.import_module(f"{__name__}.{name}").add_parser(sub)
    return ap


def _terminate(signum, frame):
    raise Terminated


def _handle_sigterm() -> None:
    """SIGTERM (``kill``, a batch system's time limit, ``docker stop``) stops the command the
    way Ctrl-C does: running work is cancelled, temporary files are removed, one line, exit
    130. Left alone when SIGTERM is ignored (``nohup``) or not in the main thread."""
    try:
        if signal.getsignal(signal.SIGTERM) is signal.SIG_DFL:
            signal.signal(signal.SIGTERM, _terminate)
    except ValueError:  # not the main thread: signals cannot be handled here
        pass


def _skip_the_final_collection() -> None:
    """At exit, the interpreter's last garbage collection walks every object still alive: a
    second or more after a Dask cluster ran here (its scheduler's state), on a loaded machine.
    Freezing them first skips that walk, but only when Dask was loaded and OMPL was not:
    without that final collection, OMPL's objects held in reference cycles outlive its
    module, and its bindings print a page of "leaked instance" lines after a route plan."""
    if _freeze_after_dask not in _at_exit:
        atexit.register(_freeze_after_dask)
        _at_exit.append(_freeze_after_dask)


def _freeze_after_dask() -> None:
    if "distributed" in sys.modules and "ompl" not in sys.modules:
        gc.freeze()


_at_exit: list = []


def main(argv=None) -> int:
    _handle_sigterm()
    _skip_the_final_collection()
    try:
        args = build_parser().parse_args(argv)
    except KeyboardInterrupt as exc:  # a signal while the subcommands' modules load or parse
        print(
            f"opah: {'terminated' if isinstance(exc, Terminated) else 'interrupted'}",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    with log_to_stderr(args.verbose + args.verbose_sub):
        return run(args.func, args)
