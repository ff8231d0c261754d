"""From a planned curve to a joint trajectory in one call (for ``PlanResult.joint_trajectory``)."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ..errors import OpahError, UnreachableError
from .joint_path import curve_joint_path
from .joint_trajectory import JointTrajectory
from .law_inputs import checked_joint_path, joint_limits, moving_waypoints
from .model import gen3
from .orientation import ToolOrientation
from .timing import DEFAULT_ACCEL_FRACTION, jerk_law, toppra_law, trapezoid_law

TIME_LAWS = ("trapezoidal", "jerk_limited", "time_optimal")


def path_motion(
    curve,
    robot=None,
    placement=None,
    time_law: str = "trapezoidal",
    *,
    n_points: int = 200,
    n_waypoints: int | None = 10,
    orientation=None,
    q0=None,
    max_velocity=None,
    max_acceleration=None,
    max_jerk=None,
    accel_fraction: float = DEFAULT_ACCEL_FRACTION,
    n_samples: int | None = None,
    dt: float | None = None,
    ik_options: dict | None = None,
    exact_arc_length: bool = False,
) -> JointTrajectory:
    """Joint-space motion of the arm's tool along ``curve``.

    The curve (scenario coordinates) is sampled at ``n_points`` points of constant arc-length
    spacing (:func:`arc_length_points`: a tabulated inverse that agrees with
    ``curve.parameter_at_length`` to ~1e-14 in t and is ~1000x faster; ``exact_arc_length=True``
    calls ``parameter_at_length`` itself), mapped into the base frame by ``placement``
    (default ``Placement()``: cm, no offset; see :func:`placement_for`) and solved by seeded
    IK from ``q0`` (default ``robot.home``); then the time law:

    - ``"trapezoidal"``: :func:`trapezoidal` through ``n_waypoints`` of the IK solutions,
      evenly spaced by arc length and including both ends (None: all ``n_points``). The arm
      stops at each waypoint (as MATLAB's trapveltraj) and moves joint-linearly between them,
      so the tool leaves the curve between waypoints by ``info["path_deviation"]`` (m).
    - ``"jerk_limited"``: :func:`jerk_limited` (Ruckig) through the same waypoints: the
      same straight joint segments and stops, with bounded jerk (``max_jerk``).
    - ``"time_optimal"``: :func:`time_optimal` (TOPP-RA) along the shape-preserving
      (PCHIP) interpolant of all ``n_points`` IK solutions: it never stops on the way.

    Args:
        curve: an :class:`opah.Curve` (2-D curves are placed in z = 0).
        robot: default :func:`gen3`.
        max_velocity, max_acceleration: override the robot's limits (number or (dof,)).
        accel_fraction: the trapezoid's acceleration time per segment time (default 1/3).
        max_jerk: the jerk limit of "jerk_limited" (number or (dof,), rad/s³).
        n_samples, dt: output sampling (default 1000 samples).
        orientation: what the tool's orientation does along the path: None (free:
            position-only IK), or a :class:`ToolOrientation` (or its dict): its axis (roll
            free) or rotation is solved at every IK point, and the timed motion keeps it
            within its ``tolerance_rad`` at every sample: the waypoint laws add waypoints
            (2k − 1 at a time, up to all n_points) until it does, and either law raises
            UnreachableError (``reason`` "orientation") when it cannot. "fixed" and
            rotation arrays are solved as :func:`solve_ik` does, without that check.
        ik_options: extra keywords for :meth:`Robot.ik` (tol, max_jump, ...).

    Returns:
        :class:`JointTrajectory`; ``info`` holds ``points`` (n_points, 3) (base frame, m),
        ``ik`` (the :class:`IKSolution`), ``t_curve`` (curve parameters), ``placement`` and,
        for the waypoint laws, ``waypoint_index`` and ``path_deviation``; with a
        :class:`ToolOrientation`, ``orientation`` and ``orientation_deviation`` (rad, the
        largest at a sample).

    Raises:
        UnreachableError: a path point the arm cannot reach (its index among the n_points
            samples and why).
    """
    if time_law not in TIME_LAWS:
        raise OpahError(f"time_law: expected one of {TIME_LAWS}, got {time_law!r}")
    robot = gen3() if robot is None else robot
    if isinstance(orientation, Mapping):
        orientation = ToolOrientation.from_dict(orientation)
    q_path, s_norm, info = curve_joint_path(
        curve, robot, placement, n_points, orientation, q0, ik_options, exact_arc_length
    )
    # The IK solution is finite: the time laws take it as it is, with the limits given here.
    dof = q_path.shape[1]
    held = orientation if isinstance(orientation, ToolOrientation) else None
    if time_law == "time_optimal":
        q_path = checked_joint_path(q_path, s_norm)
        vmax, amax = joint_limits(robot, dof, max_velocity, max_acceleration)
        traj = toppra_law(q_path, s_norm, vmax, amax, None, robot, n_samples, dt, {})
        traj.info.update(info)
        if held is not None:
            turn = _held(traj, robot, held, "the interpolant of the IK points", n_points)
            traj.info.update(orientation=held, orientation_deviation=turn)
        return traj
    n = q_path.shape[0]
    k = n if n_waypoints is None else int(n_waypoints)
    if not 2 <= k <= n:
        raise OpahError(
            f"n_waypoints: expected 2 ≤ n_waypoints ≤ n_points = {n}, got {n_waypoints}"
        )
    vmax, amax = joint_limits(robot, dof, max_velocity, max_acceleration)
    while True:
        idx = np.unique(np.round(np.linspace(0, n - 1, k)).astype(int))
        q = moving_waypoints(q_path[idx])
        if time_law == "jerk_limited":
            traj = jerk_law(q, vmax, amax, max_jerk, robot, n_samples, dt)
        else:
            traj = trapezoid_law(q, vmax, amax, accel_fraction, robot, n_samples, dt)
        if held is None:
            break
        # Joint-linear segments turn the tool between waypoints: add waypoints until the
        # timed motion keeps the orientation within its tolerance at every sample.
        turn = float(held.deviation(_frames(robot, traj.q)).max())
        if turn <= held.tolerance_rad:
            traj.info.update(orientation=held, orientation_deviation=turn)
            break
        if k == n:
            _held(traj, robot, held, f"{n} waypoints (every IK point)", n_points)
        k = min(n, 2 * k - 1)
    tool = _frames(robot, traj.q)[:, :3, 3]
    pts = info["points"]
    # Distance of each trajectory sample from the sampled path (a polyline of n_points).
    dev = _polyline_distance(tool, pts)
    traj.info.update(info, waypoint_index=idx, path_deviation=float(dev.max()))
    return traj


def _frames(robot, q) -> np.ndarray:
    """(m, 4, 4) TCP frames of the timed motion's samples (finite: the laws' own output)."""
    return robot.chain.fk(np.ascontiguousarray(q))


def _held(traj, robot, held: ToolOrientation, what: str, n_points: int) -> float:
    """The largest angle (rad) by which ``traj`` leaves ``held``; UnreachableError when it
    exceeds the tolerance."""
    dev = held.deviation(_frames(robot, traj.q))
    i = int(np.argmax(dev))
    if dev[i] > held.tolerance_rad:
        raise UnreachableError(
            f"orientation: the timed motion through {what} turns the tool "
            f"{np.degrees(dev[i]):.3f}° from the {held.mode} held at t = {traj.t[i]:.4f} s, "
            f"more than its tolerance of {np.degrees(held.tolerance_rad):.3f}° (raise n_points, "
            f"now {n_points}, or the tolerance)",
            reason="orientation",
        )
    return float(dev[i])


def _polyline_distance(x: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """(m,) distance of each point of x (m, 3) to the polyline poly (n, 3)."""
    a, b = poly[:-1], poly[1:]
    ab = b - a
    best = np.full(len(x), np.inf)
    denom = np.maximum((ab * ab).sum(1), 1e-300)
    for start in range(0, len(x), 256):
        xs = x[start : start + 256, None, :]
        u = np.clip(((xs - a) * ab).sum(-1) / denom, 0.0, 1.0)
        d = np.linalg.norm(xs - (a + u[..., None] * ab), axis=-1).min(axis=1)
        best[start : start + 256] = d
    return best
