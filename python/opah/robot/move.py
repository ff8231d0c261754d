"""A move from a given configuration to a trajectory's start, prepended to it.

A robot executes a trajectory only from where it stands (Kortex requires the first point to
equal the arm's current position). :func:`prepend_move` adds a rest-to-rest straight
joint-space move (trapezoidal, :func:`opah.robot.trapezoidal`) from ``q_from`` to the
trajectory's first configuration, then the trajectory itself, on one time grid.
"""

from __future__ import annotations

import math

import numpy as np

from .._validate import as_array, finite
from ..errors import ArrayShapeError, OpahError
from .joint_trajectory import JointTrajectory
from .timing import trapezoidal

__all__ = ["prepend_move"]


def prepend_move(
    traj: JointTrajectory,
    q_from,
    robot,
    *,
    max_velocity=None,
    max_acceleration=None,
    dt: float | None = None,
) -> JointTrajectory:
    """``traj`` preceded by a rest-to-rest move from ``q_from`` (dof,) rad to its start.

    Continuous joints of ``traj`` are shifted by whole turns so that its start lies within
    π of ``q_from`` (the same physical motion; the move then takes the short way). ``traj``
    must start at rest. Limits as :func:`opah.robot.trapezoidal` (default the robot's);
    with ``dt`` the result is sampled every ``dt`` s from 0 (``traj`` must be too).

    Returns a :class:`JointTrajectory` (law ``"move+<law>"``) whose ``info`` has
    ``move_duration`` (s), the limits and ``placement`` of ``traj``.
    """
    q0 = finite(as_array(q_from, "from"), "from")
    if q0.shape != (traj.dof,):
        raise ArrayShapeError(f"from: expected {traj.dof} joint values, got shape {q0.shape}")
    if not robot.within_limits(q0):
        raise OpahError(f"from: {np.degrees(q0).round(3).tolist()}° is outside the joint limits")
    if np.abs(traj.qd[0]).max() > 1e-9:
        raise OpahError("from: the trajectory must start at rest to prepend a move")
    q = traj.q.copy()
    for j, kind in enumerate(robot.joint_types):
        if kind == "continuous":
            q[:, j] -= 2.0 * math.pi * round((q[0, j] - q0[j]) / (2.0 * math.pi))
    if np.array_equal(q0, q[0]):
        return traj
    move = trapezoidal(
        np.array([q0, q[0]]),
        max_velocity,
        max_acceleration,
        robot=robot,
        **({"dt": dt} if dt is not None else {"n_samples": 200}),
    )
    m = len(move.t)
    if dt is not None:
        t = np.arange(m + len(traj.t) - 1, dtype=float) * dt
    else:
        t = np.concatenate([move.t, move.t[-1] + traj.t[1:]])
    info = {
        k: v
        for k, v in (traj.info or {}).items()
        if k in ("placement", "points", "path_deviation", "ik", "tool")
    }
    info.update(
        move_duration=float(move.t[-1]),
        max_velocity=np.maximum(move.info["max_velocity"], _limit(traj, "max_velocity")),
        max_acceleration=np.maximum(
            move.info["max_acceleration"], _limit(traj, "max_acceleration")
        ),
    )
    return JointTrajectory(
        t=t,
        q=np.vstack([move.q, q[1:]]),
        qd=np.vstack([move.qd, traj.qd[1:]]),
        qdd=np.vstack([move.qdd, traj.qdd[1:]]),
        joint_names=list(traj.joint_names),
        law=f"move+{traj.law}",
        info=info,
    )


def _limit(traj: JointTrajectory, key: str) -> np.ndarray:
    v = (traj.info or {}).get(key)
    if v is None:
        arr = traj.qd if key == "max_velocity" else traj.qdd
        return np.abs(arr).max(axis=0)
    return np.asarray(v, dtype=float)
