"""The ``opah`` command line. ``opah plan`` with no arguments plans the paper's Example 1.

One module per subcommand (``plan``, ``sweep``, ``reproduce``, ``check``, ``surface``, ``motion``,
``figures``, ``report``), each with ``add_parser(sub)`` and ``run(args)``; what they share
(progress bar, number formatting, error → exit code) is in :mod:`opah.cli.common`.

Exit codes: 0 ok, 1 bad input (usage errors included; a one-line message naming the option,
or the file and the field), 2 infeasible (no pair of curves clears the obstacles), 3 an
internal error, 130 interrupted; see :mod:`opah.cli.common`.
"""

from __future__ import annotations

import argparse

from .. import __version__
from . import check, figures, motion, plan, report, reproduce, surface, sweep
from .common import EXIT_CODES_HELP, VERBOSE_HELP, HelpFormatter, Parser, log_to_stderr, run
from .plan import format_plan

__all__ = ["build_parser", "format_plan", "main"]

# In the order `opah --help` lists them.
_SUBCOMMANDS = (plan, sweep, reproduce, check, surface, motion, figures, report)


def build_parser() -> argparse.ArgumentParser:
    ap = Parser(
        prog="opah",
        description="Optimal end-effector paths (OPA-H) with Bézier curves with three shape parameters.",
        epilog=EXIT_CODES_HELP,
        formatter_class=HelpFormatter,
    )
    ap.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    ap.add_argument("-v", "--verbose", action="count", default=0, help=VERBOSE_HELP)
    sub = ap.add_subparsers(dest="command", required=True)
    for module in _SUBCOMMANDS:
        module.add_parser(sub)
    return ap


def main(argv=None) -> int:
    try:
        args = build_parser().parse_args(argv)
    except KeyboardInterrupt:  # pragma: no cover - Ctrl-C while parsing
        return run(_interrupted, None)
    with log_to_stderr(args.verbose + args.verbose_sub):
        return run(args.func, args)


def _interrupted(_):  # pragma: no cover
    raise KeyboardInterrupt
