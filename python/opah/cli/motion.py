"""``opah motion``: joint-space motion of a Kinova Gen3 along a plan's pair."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import OpahError
from ..planning import PlanResult
from ..robot import gen3
from ..robot.export import FORMATS, KORTEX_LIMITS, atomic_write_text, render
from .common import add_command, check_out_file, count

LAWS = ("trapezoidal", "jerk-limited", "time-optimal")
# IK per point takes tens of µs and the samples of a trajectory grow with it: 10⁵ is minutes,
# 10¹² would exhaust memory (the core aborts on a failed allocation).
MAX_POINTS = 100_000


def add_parser(sub) -> None:
    p = add_command(sub, "motion", help="joint-space motion of a Kinova Gen3 along a plan's pair")
    p.add_argument("result", help="result.json written by opah plan --out")
    p.add_argument(
        "--law",
        choices=LAWS,
        default=None,
        help="time law: trapveltraj-shaped trapezoids (default), Ruckig, or TOPP-RA",
    )
    p.add_argument("--time-optimal", action="store_true", help="same as --law time-optimal")
    p.add_argument(
        "--accel-fraction",
        type=float,
        default=1 / 3,
        help="trapezoid: acceleration time per segment time (default 1/3, as trapveltraj)",
    )
    p.add_argument(
        "--points", type=count(2, MAX_POINTS), default=200, help="path points solved by IK"
    )
    p.add_argument(
        "--format",
        choices=FORMATS,
        default="csv",
        help="csv (SI units), ros2 (trajectory_msgs/JointTrajectory YAML) or kortex "
        "(PlayPreComputedJointTrajectory JSON: 1 ms steps, degrees, timed within Kortex's limits)",
    )
    p.add_argument("--out", help="file of the optimal curve's trajectory (the partner's beside it)")
    p.set_defaults(func=run)


def run(args) -> int:
    if args.out:
        out = Path(args.out)
        check_out_file(out)
        check_out_file(out.with_name(out.stem + "_partner" + out.suffix))
    result = PlanResult.from_json(args.result)
    if not result.ok:
        raise OpahError(f"{args.result}: the plan is {result.status}: {result.reason}")
    if args.time_optimal and args.law not in (None, "time-optimal"):
        raise OpahError(f"--time-optimal contradicts --law {args.law}")
    law = "time_optimal" if args.time_optimal else (args.law or "trapezoidal").replace("-", "_")
    options = {"n_points": args.points}
    if law == "trapezoidal":
        options["accel_fraction"] = args.accel_fraction
    robot = gen3()
    if args.format == "kortex":
        # Kortex takes a point every 1 ms and rejects any beyond its hard limits: time the
        # motion within the tighter of the arm's and Kortex's limits.
        deg = np.pi / 180
        options.update(
            dt=KORTEX_LIMITS.step,
            max_velocity=np.minimum(robot.max_velocity, KORTEX_LIMITS.max_velocity * deg),
            max_acceleration=np.minimum(
                robot.max_acceleration, KORTEX_LIMITS.max_acceleration * deg
            ),
        )
    best, partner = result.joint_trajectory(robot=robot, time_law=law, **options)
    cmp_ = result.comparison()
    assert cmp_ is not None  # an ok plan has its pair
    names = [cmp_.optimal.label, cmp_.pair.label]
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
        other = out.with_name(out.stem + "_partner" + out.suffix)
        # Validate both before writing either: no half-exported pair.
        texts = [render(traj, args.format, robot=robot) for traj in (best, partner)]
        for path, text in zip((out, other), texts, strict=True):
            atomic_write_text(path, text)
        print(f"wrote {out} and {other} ({args.format})")
    return 0
