"""``opah reproduce``: recompute the lengths of the paper's tables."""

from __future__ import annotations

from ..paper.reproduce import report
from .common import add_command


def add_parser(sub) -> None:
    p = add_command(sub, "reproduce", help="recompute the lengths of the paper's tables")
    p.add_argument("--example", type=int, choices=(1, 2, 3))
    p.set_defaults(func=run)


def run(args) -> int:
    text, _ = report((args.example,) if args.example else (1, 2, 3))
    print(text)
    return 0
