"""What the time laws take and give: joint limits and positions checked, waypoints that move,
a joint path with its parameter, the sample times; and the check that a trajectory starts and
ends at rest. Joints in rad (m for prismatic), limits in rad/s and rad/s², times in s."""

from __future__ import annotations

import math

import numpy as np

from .._validate import as_array, finite, positive
from ..errors import ArrayShapeError, OpahError
from .model import check_joint_limits

__all__ = [
    "MAX_DT",
    "MAX_JOINT_POSITION",
    "MAX_SAMPLES",
    "check_joint_positions",
    "checked_joint_path",
    "end_at_rest",
    "joint_limits",
    "joint_names_of",
    "limits_of",
    "moving_waypoints",
    "time_grid",
    "waypoints_of",
]


#: Joint positions the time laws accept, in rad (or m): the arm clearance's limit (the core's
#: MAX_JOINT_MAGNITUDE), so that a displacement over a limit stays far inside float64.
MAX_JOINT_POSITION = 1e6
#: The most samples a time law writes (n_samples, or duration / dt).
MAX_SAMPLES = 10_000_000
#: The longest sampling step, in s (31 years, the arm clearance's time limit): squares of the
#: stretched segment times then stay far inside float64.
MAX_DT = 1e9


def limits_of(value, robot, attr: str, dof: int, name: str) -> np.ndarray:
    """(dof,) the limit ``value`` (a number or (dof,)), or the robot's ``attr``; named ``name``."""
    if value is None:
        if robot is None:
            raise OpahError(f"{name}: give {name} or a robot to take it from")
        value = getattr(robot, attr)
    arr = as_array(value, name)
    if not np.isfinite(arr).all():
        raise OpahError(f"{name}: every joint needs a finite limit, got {value}")
    if np.ndim(value) == 0:
        arr = np.full(dof, float(np.reshape(arr, -1)[0]))
    if arr.shape != (dof,):
        raise ArrayShapeError(f"{name}: expected a number or shape ({dof},), got {arr.shape}")
    return check_joint_limits(arr, name)


def check_joint_positions(q: np.ndarray, name: str) -> np.ndarray:
    """``q`` (finite) with every entry within ±:data:`MAX_JOINT_POSITION`, or an OpahError."""
    big = np.abs(q) > MAX_JOINT_POSITION
    if big.any():
        idx = tuple(int(i) for i in np.argwhere(big)[0])
        raise OpahError(
            f"{name}: {name}[{', '.join(map(str, idx))}] = {q[idx]:g} is beyond "
            f"±{MAX_JOINT_POSITION:g} rad (or m)"
        )
    return q


def joint_names_of(robot, dof: int) -> list[str]:
    """The robot's joint names, or joint_1 … joint_dof."""
    if robot is not None and len(robot.joint_names) == dof:
        return list(robot.joint_names)
    return [f"joint_{i + 1}" for i in range(dof)]


def time_grid(duration: float, n_samples: int | None, dt: float | None) -> tuple[np.ndarray, float]:
    """Sample times and the time stretch c ≥ 1 applied to the law (t_law = t / c).

    ``n_samples`` (default 1000): exactly that many uniform samples on [0, duration], c = 1.
    ``dt``: samples k·dt, k = 0..K with K = ceil(duration / dt); the law is slowed uniformly
    by c = K·dt / duration so that it ends exactly on the last sample (slowing keeps every
    velocity and acceleration limit). Both are strictly increasing.
    """
    if dt is not None:
        if n_samples is not None:
            raise OpahError("n_samples, dt: give one of them, not both")
        dt = positive(dt, "dt")
        if dt > MAX_DT:
            raise OpahError(f"dt: at most {MAX_DT:g} s, got {dt:g}")
        steps = duration / dt
        if steps > MAX_SAMPLES:  # before ceil: 1e300 steps would not fit an int's repr
            raise OpahError(
                f"dt: {steps:.3g} samples for a {duration:.6g} s motion (at most "
                f"{MAX_SAMPLES:_}); use a larger dt"
            )
        k = max(1, math.ceil(steps - 1e-9))
        t = np.arange(k + 1, dtype=float) * dt
        return t, (k * dt) / duration
    try:
        n = 1000 if n_samples is None else int(n_samples)
    except (TypeError, ValueError, OverflowError):
        raise OpahError(f"n_samples: an integer ≥ 2, got {n_samples!r}") from None
    if n < 2 or (n_samples is not None and n != n_samples):
        raise OpahError(f"n_samples: an integer ≥ 2, got {n_samples}")
    if n > MAX_SAMPLES:
        raise OpahError(f"n_samples: at most {MAX_SAMPLES:_}, got {n_samples}")
    return np.linspace(0.0, duration, n), 1.0


def waypoints_of(q_waypoints) -> np.ndarray:
    """``q_waypoints`` as (k ≥ 2, dof) finite float64 that move (:func:`moving_waypoints`)."""
    q = finite(as_array(q_waypoints, "q_waypoints"), "q_waypoints")
    if q.ndim != 2 or q.shape[0] < 2:
        raise ArrayShapeError(f"q_waypoints: expected shape (k, dof) with k ≥ 2, got {q.shape}")
    return moving_waypoints(q)


def moving_waypoints(q: np.ndarray) -> np.ndarray:
    """``q`` (k ≥ 2, dof) finite float64 waypoints (an IK solution's rows, say) within
    ±:data:`MAX_JOINT_POSITION` of which two differ, or an OpahError naming ``q_waypoints``."""
    check_joint_positions(q, "q_waypoints")
    if not (np.abs(np.diff(q, axis=0)) > 0).any():
        raise OpahError("q_waypoints: all waypoints are equal; there is no motion to time")
    return q


def checked_joint_path(q_path: np.ndarray, ss: np.ndarray) -> np.ndarray:
    """``q_path`` (k, dof) finite (an IK solution) within ±:data:`MAX_JOINT_POSITION`, with
    ``ss`` (k,) finite and strictly increasing; else an OpahError naming ``path`` or ``ss``."""
    check_joint_positions(q_path, "path")
    if ss.shape != (q_path.shape[0],) or (np.diff(ss) <= 0).any():
        raise OpahError(f"ss: expected ({q_path.shape[0]},) strictly increasing")
    return q_path


def joint_limits(robot, dof: int, max_velocity=None, max_acceleration=None):
    """(vmax, amax) (dof,) each: the limits given (a number or (dof,)) or the robot's."""
    vmax = limits_of(max_velocity, robot, "max_velocity", dof, "max_velocity")
    amax = limits_of(max_acceleration, robot, "max_acceleration", dof, "max_acceleration")
    return vmax, amax


def end_at_rest(qd: np.ndarray, qdd: np.ndarray) -> None:
    """Every law ends at rest: the last sample's velocity and acceleration are 0 (the
    deceleration ends there; the arm then holds still)."""
    qd[-1] = 0.0
    qdd[-1] = 0.0
