"""From a curve to a joint path: points of constant arc-length spacing, placed in the robot's
base frame, solved by seeded IK (the path every time law then times).

Points are (n, 3) float64 in scenario units before the placement, m after; joints in rad.
"""

from __future__ import annotations

import numpy as np

from ..curve.path import MAX_POINTS, Path
from ..errors import OpahError, UnreachableError
from .placement import Placement
from .tool import tool_record

__all__ = ["arc_length_points", "curve_joint_path"]


def arc_length_points(
    curve, n_points: int, *, exact: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """(t (n,), s (n,) normalised arc length) for n points of constant arc-length spacing.

    The default is the core's one-sweep table (:meth:`opah.Curve.arc_length_points`: each
    point to 1e-13 relative in s). ``exact=True`` calls ``curve.parameter_at_length`` for each
    point instead (the same tolerance, one integral from 0 per Newton step). A multi-segment
    :class:`opah.Path` always places its points that way, segment by segment.
    """
    if isinstance(n_points, bool) or not isinstance(n_points, (int, np.integer)):
        raise OpahError(f"n_points: expected an integer, got {n_points!r}")
    n = int(n_points)
    if n < 2:
        raise OpahError(f"n_points: at least 2, got {n_points}")
    if n > MAX_POINTS:  # 10¹² would make the core abort on a failed allocation
        raise OpahError(f"n_points: at most {MAX_POINTS:_}, got {n:_}")
    if exact and not isinstance(curve, Path):
        length = curve.length()
        s = np.linspace(0.0, length, n)
        t = np.asarray(curve.parameter_at_length(s), dtype=float)
        return t, s / length
    return curve.arc_length_points(n)


def curve_joint_path(
    curve, robot, placement, n_points, orientation, q0, ik_options, exact_arc_length=False
):
    """(q (n, dof) rad, s (n,) normalised arc length, info) of ``curve`` sampled at n points of
    constant arc-length spacing, mapped to the robot's base frame by ``placement`` (default
    ``Placement()``) and solved by seeded IK; an unreachable point names its curve parameter.
    """
    placement = Placement() if placement is None else placement
    t, s_norm = arc_length_points(curve, n_points, exact=exact_arc_length)
    pts = curve.evaluate(t)
    if pts.shape[1] == 2:  # a planar scenario lies in z = 0
        pts = np.column_stack([pts, np.zeros(len(pts))])
    base = placement.apply(pts)
    try:
        sol = robot.ik(base, orientation, q0, **(ik_options or {}))
    except UnreachableError as exc:
        # Say where on the curve: the index alone means little to a caller holding a Curve.
        i = exc.index
        if i is None:
            raise
        p = pts[i]
        raise UnreachableError(
            f"path point {i} of {len(pts)} (curve t = {t[i]:.6f}, scenario point "
            f"({p[0]:.6g}, {p[1]:.6g}, {p[2]:.6g}), {placement!r}): {exc}",
            index=i,
            reason=exc.reason,
            t=float(t[i]),
        ) from None
    info = {"points": base, "ik": sol, "t_curve": t, "placement": placement}
    # The export check needs the arm that made the motion, tool included.
    info["tool"] = tool_record(robot)
    return sol.q, s_norm, info
