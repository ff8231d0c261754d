"""``opah motion``: joint-space motion of a Kinova Gen3 along a plan's pair, or along a
route's whole path (every segment, one motion). With ``--out``, each motion is checked as
written (the Gen3's joint limits, the whole arm's clearance from the plan's scene:
:func:`check_written`) and refused unless it passes or ``--unchecked`` is given."""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import warnings
from pathlib import Path

import numpy as np

from .. import _atomic
from ..errors import OpahError
from ..planning import PlanResult
from ..robot.export import FORMATS, KORTEX_LIMITS, render
from ..robot.motion_check import UncheckedMotionWarning, check_motion
from ..robot.move import prepend_move
from .common import add_command, check_out_file, count
from .tool_options import add_tool_arguments, orientation_from, tool_from

LAWS = ("trapezoidal", "jerk-limited", "time-optimal")
# IK per point takes tens of µs and the samples of a trajectory grow with it: 10⁵ is minutes,
# 10¹² would exhaust memory (the core aborts on a failed allocation).
MAX_POINTS = 100_000

#: Largest acceleration limit accepted (rad/s²): far beyond any arm's.
MAX_ACCEL = 1000.0


def accel(text: str) -> float:
    """An argparse type: an acceleration limit in rad/s², 0 < a ≤ ``MAX_ACCEL``."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected rad/s², got {text!r}") from None
    if not (math.isfinite(v) and 0.0 < v <= MAX_ACCEL):
        raise argparse.ArgumentTypeError(
            f"expected an acceleration in rad/s² in (0, {MAX_ACCEL:g}], got {text!r}"
        )
    return v


accel.__name__ = "rad/s²"


def configuration(text: str) -> np.ndarray:
    """An argparse type: 7 comma-separated joint angles in degrees → (7,) rad."""
    try:
        vals = [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected 7 comma-separated joint angles in degrees, got {text!r}"
        ) from None
    if len(vals) != 7 or not all(math.isfinite(v) and abs(v) <= 3600.0 for v in vals):
        raise argparse.ArgumentTypeError(
            f"expected 7 finite comma-separated joint angles in degrees (|θ| ≤ 3600), got {text!r}"
        )
    return np.radians(vals)


configuration.__name__ = "degrees"


def add_parser(sub) -> None:
    p = add_command(
        sub, "motion", help="joint-space motion of a Kinova Gen3 along a plan's pair or route"
    )
    p.add_argument("result", help="result.json written by opah plan --out")
    p.add_argument(
        "--law",
        choices=LAWS,
        default=None,
        help="time law: trapveltraj-shaped trapezoids (default; with --format kortex: "
        "time-optimal), Ruckig, or TOPP-RA",
    )
    p.add_argument("--time-optimal", action="store_true", help="same as --law time-optimal")
    p.add_argument(
        "--accel-fraction",
        type=float,
        default=1 / 3,
        help="trapezoid: acceleration time per segment time (default 1/3, as trapveltraj)",
    )
    p.add_argument(
        "--points",
        type=count(2, MAX_POINTS),
        default=200,
        help=f"path points solved by IK (≤ {MAX_POINTS})",
    )
    p.add_argument(
        "--max-accel",
        type=accel,
        metavar="A",
        help="acceleration limit of every joint (rad/s²) for the time law; with --format "
        "kortex it also replaces the 1 °/s² of Kinova's PlayPreComputedJointTrajectory page "
        "(e.g. 4.94, ros_kortex's hard_joint_limits.yaml for joints 1–4)",
    )
    p.add_argument(
        "--from",
        dest="q_from",
        type=configuration,
        metavar="Q0",
        help="the arm's current joint angles (7 comma-separated degrees): prepend a "
        "rest-to-rest move from there to the path's start (Kortex requires the first point to "
        "be the arm's current position)",
    )
    add_tool_arguments(p)  # overriding the plan's (its arm stage's, else its scenario's)
    p.add_argument(
        "--format",
        choices=FORMATS,
        default="csv",
        help="csv (SI units), ros2 (trajectory_msgs/JointTrajectory YAML) or kortex "
        "(PlayPreComputedJointTrajectory JSON: 1 ms steps, degrees, time-optimal within the "
        "tighter of the arm's and Kortex's limits)",
    )
    p.add_argument(
        "--out",
        help="file of the optimal curve's trajectory (the partner's beside it); for a route, "
        "of the whole path's",
    )
    p.add_argument(
        "--unchecked",
        action="store_true",
        help="write the motion even if it breaks the Gen3's joint limits or the whole-arm "
        "clearance (by default every motion is checked as written, against the plan's "
        "scene and its --arm-clearance margin, else 0, and refused if it fails): unsafe, "
        "for inspection only",
    )
    p.set_defaults(func=run)


def arm_margin(result) -> float:
    """The whole-arm margin (m) an exported motion must keep: the plan's ``--arm-clearance``,
    else 0 (no link or tool capsule may touch or enter an obstacle)."""
    arm = result.settings.get("arm_clearance") or {}
    return float(arm.get("margin") or 0.0)


def check_written(result, robot, names, trajs) -> None:
    """Checks each motion as it will be written (its law, points, tool and ``--from`` move):
    the robot's joint limits and the whole arm's clearance from the plan's scene
    (:func:`opah.robot.check_motion`). Prints each verdict; raises OpahError on the first
    failure, before anything is written."""
    margin = arm_margin(result)
    for name, traj in zip(names, trajs, strict=True):
        verdict = check_motion(traj, robot, result.scenario.obstacles, margin)
        if not verdict.ok:
            fix = (
                "plan with --arm-clearance to choose an arm-clear pair, "
                if verdict.limit is None
                else "keep --max-accel within the Gen3's limits and --from within its joint range, "
            )
            raise OpahError(
                f"{name.strip()}: the motion fails its check, nothing written: "
                f"{verdict.reason()} ({fix}or --unchecked writes it anyway)"
            )
        print(f"  checked {name.strip()}: {verdict.reason()}")


def run(args) -> int:
    result = PlanResult.from_json(args.result)
    if not result.ok:
        raise OpahError(f"{args.result}: the plan is {result.status}: {result.reason}")
    # A route has one path (every segment, one motion); a pair has the optimal curve and
    # its partner, written side by side.
    route = result.pair is None and result.route_path is not None
    if args.out:
        out = Path(args.out)
        check_out_file(out)
        if not route:
            check_out_file(out.with_name(out.stem + "_partner" + out.suffix))
    if args.time_optimal and args.law not in (None, "time-optimal"):
        raise OpahError(f"--time-optimal contradicts --law {args.law}")
    default_law = "time_optimal" if args.format == "kortex" else "trapezoidal"
    law = "time_optimal" if args.time_optimal else (args.law or default_law).replace("-", "_")
    options: dict = {"n_points": args.points}
    if law == "trapezoidal":
        options["accel_fraction"] = args.accel_fraction
    robot = tool_from(args)
    if robot is None:
        try:
            robot = result.robot()
        except OpahError as exc:
            raise OpahError(f"{args.result}: {exc}") from None
    vmax, amax = robot.max_velocity, robot.max_acceleration
    if args.max_accel is not None:
        amax = np.full(robot.dof, args.max_accel)
    limits = KORTEX_LIMITS
    dt = None
    if args.format == "kortex":
        # Kortex takes a point every 1 ms and rejects any beyond its hard limits: time the
        # motion within the tighter of the arm's and Kortex's limits, 1e-6 below them so that
        # the float32 values of the message stay within them too.
        if args.max_accel is not None:
            limits = dataclasses.replace(limits, max_acceleration=math.degrees(args.max_accel))
        kv, ka = limits.radians()
        vmax = np.minimum(vmax, kv) * (1 - 1e-6)
        amax = np.minimum(amax, ka) * (1 - 1e-6)
        dt = limits.step
        options["dt"] = dt
    options.update(max_velocity=vmax, max_acceleration=amax)
    given, held = orientation_from(args)
    if not given:
        try:
            held = result.orientation()
        except OpahError as exc:
            raise OpahError(f"{args.result}: {exc}") from None
    options["orientation"] = held
    if route:
        path = result.route_path
        assert path is not None
        trajs = [result.path_trajectory(robot=robot, time_law=law, **options)]
        joins = f", joins {'/'.join(path.continuity)}" if len(path) > 1 else ""
        names = [f"route ({len(path)} segment(s){joins})"]
    else:
        trajs = list(result.joint_trajectory(robot=robot, time_law=law, **options))
        cmp_ = result.comparison()
        assert cmp_ is not None  # an ok plan has its pair
        names = [cmp_.optimal.label, cmp_.pair.label]
    if args.q_from is not None:
        trajs = [
            prepend_move(traj, args.q_from, robot, max_velocity=vmax, max_acceleration=amax, dt=dt)
            for traj in trajs
        ]
    print(
        f"{law.replace('_', '-')} joint motion of a Kinova Gen3, placement "
        f"{trajs[0].info['placement']!r}" + ("" if held is None else f", the tool holding {held!r}")
    )
    for name, traj in zip(names, trajs, strict=True):
        dev = traj.info.get("path_deviation")
        extra = f", max deviation from the path {dev * 1e3:.2f} mm" if dev is not None else ""
        move = traj.info.get("move_duration")
        if move is not None:
            extra += f", starting with a {move:.3f} s move from --from"
        print(
            f"  {name:18s} duration {traj.duration:.3f} s, peak |qd| {np.abs(traj.qd).max():.4f} rad/s, "
            f"peak |qdd| {np.abs(traj.qdd).max():.4f} rad/s², IK error ≤ {traj.info['ik'].error.max():.1e} m{extra}"
        )
    if args.out:
        out = Path(args.out)
        files = [out] if route else [out, out.with_name(out.stem + "_partner" + out.suffix)]
        # Validate both before writing either, and replace both together: no half-exported
        # pair (a full disk while writing leaves the previous files as they were). The
        # format's rules first, then the motion check, then the files.
        with warnings.catch_warnings():  # checked below, or --unchecked says so
            warnings.simplefilter("ignore", UncheckedMotionWarning)
            texts = [
                render(traj, args.format, robot=robot, limits=limits, check=False) for traj in trajs
            ]
        if args.unchecked:
            print(
                "opah: warning: --unchecked: the motion's joint limits and whole-arm clearance "
                "are not checked; do not run it on an arm before checking it",
                file=sys.stderr,
            )
        else:
            check_written(result, robot, names, trajs)
        with _atomic.replacing() as stage:
            for file, text in zip(files, texts, strict=True):
                stage(file).write_text(text, encoding="utf-8")
        print(f"wrote {' and '.join(map(str, files))} ({args.format})")
    return 0
