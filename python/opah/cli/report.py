"""``opah report``: a self-contained HTML page of a plan result."""

from __future__ import annotations

from .common import add_command, check_out_file, trajectories_or_none
from .tool_options import add_tool_arguments, orientation_from, tool_from


def add_parser(sub) -> None:
    p = add_command(sub, "report", help="a self-contained HTML page of a plan result")
    p.add_argument("result", help="result.json written by opah plan --out")
    p.add_argument("--out", default="report.html")
    p.add_argument(
        "--pareto",
        action="store_true",
        help="also sweep the plan's scenario (same samples and seed) for its ε-Pareto front "
        "and show it, the chosen pair marked (costs a full sweep)",
    )
    add_tool_arguments(p)  # overriding the plan's (its arm stage's, else its scenario's)
    p.set_defaults(func=run)


def run(args) -> int:
    # The report's modules (the plot stack, the robot) only when writing one.
    from ..errors import OpahError
    from ..planning import PlanResult
    from ..report import write_report
    from ..robot import JointTrajectory, arm_clearance

    check_out_file(args.out, suffixes=(".html", ".htm"))
    given, held = orientation_from(args)
    robot = tool_from(args)
    result = PlanResult.from_json(args.result)
    try:
        if robot is None:
            robot = result.robot()  # with the tool the plan's arm stage carried
        if not given:
            held = result.orientation()  # and the orientation it held: checked here
    except OpahError as exc:
        raise OpahError(f"{args.result}: {exc}") from None
    cell = {"robot": robot, "orientation": held}
    traj = trajectories_or_none(result, **cell) if result.ok else None
    fast = arm = None
    if traj is not None:
        fast = trajectories_or_none(result, time_law="time_optimal", **cell)
        first = traj if isinstance(traj, JointTrajectory) else traj[0]  # a route's, the optimal's
        arm = arm_clearance(robot, first, result.scenario.obstacles, first.info["placement"])
    front = None
    if args.pareto:
        from ..engine import sweep

        front = sweep(result.scenario, reducers=("counts", "pareto")).pareto
    path = write_report(
        result, args.out, trajectories=traj, time_optimal=fast, arm=arm, front=front
    )
    print(f"wrote {path}")
    return 0
