"""``opah check``: validate and summarise a scenario file."""

from __future__ import annotations

from ..scenario import Scenario
from .common import add_command


def add_parser(sub) -> None:
    p = add_command(sub, "check", help="validate and summarise a scenario file")
    p.add_argument("scenario")
    p.set_defaults(func=run)


def run(args) -> int:
    sc = Scenario.from_file(args.scenario)
    print(sc.summary())
    print("ok")
    return 0
