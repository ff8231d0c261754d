"""``opah motion``: joint-space motion of a Kinova Gen3 along a plan's pair."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import OpahError
from ..planner import PlanResult
from .common import add_command


def add_parser(sub) -> None:
    p = add_command(sub, "motion", help="joint-space motion of a Kinova Gen3 along a plan's pair")
    p.add_argument("result", help="result.json written by opah plan --out")
    p.add_argument("--time-optimal", action="store_true", help="TOPP-RA instead of trapezoids")
    p.add_argument("--points", type=int, default=200, help="path points solved by IK")
    p.add_argument("--out", help="CSV of the optimal curve's trajectory (the partner's beside it)")
    p.set_defaults(func=run)


def run(args) -> int:
    result = PlanResult.from_json(args.result)
    if not result.ok:
        raise OpahError(f"{args.result}: the plan is {result.status}: {result.reason}")
    law = "time_optimal" if args.time_optimal else "trapezoidal"
    best, partner = result.joint_trajectory(time_law=law, n_points=args.points)
    p = result.pair
    assert p is not None  # an ok plan has its pair
    names = [
        result.curve_name(p.polygon, p.best is p.partner) + " (optimal)",
        result.curve_name(p.polygon, p.best is not p.partner) + " (its pair)",
    ]
    print(
        f"{law.replace('_', '-')} joint motion of a Kinova Gen3, placement {best.info['placement']!r}"
    )
    for name, traj in zip(names, (best, partner), strict=True):
        dev = traj.info.get("path_deviation")
        extra = f", max deviation from the path {dev * 1e3:.2f} mm" if dev is not None else ""
        print(
            f"  {name:18s} duration {traj.duration:.3f} s, peak |qd| {np.abs(traj.qd).max():.4f} rad/s, "
            f"peak |qdd| {np.abs(traj.qdd).max():.4f} rad/s², IK error ≤ {traj.info['ik'].error.max():.1e} m{extra}"
        )
    if args.out:
        out = Path(args.out)
        best.to_csv(out)
        other = out.with_name(out.stem + "_partner" + out.suffix)
        partner.to_csv(other)
        print(f"wrote {out} and {other}")
    return 0
