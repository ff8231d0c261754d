"""``opah report``: a self-contained HTML page of a plan result."""

from __future__ import annotations

from ..planner import PlanResult
from ..report import write_report
from .common import trajectories_or_none


def add_parser(sub) -> None:
    p = sub.add_parser("report", help="a self-contained HTML page of a plan result")
    p.add_argument("result", help="result.json written by opah plan --out")
    p.add_argument("--out", default="report.html")
    p.set_defaults(func=run)


def run(args) -> int:
    result = PlanResult.from_json(args.result)
    path = write_report(
        result, args.out, trajectories=trajectories_or_none(result) if result.ok else None
    )
    print(f"wrote {path}")
    return 0
