"""The check of a motion about to be exported: joint limits and the whole arm's clearance.

A plan's whole-arm stage proves one motion clear (its time law, its point count, its tool). A
motion exported with another law, other points, another tool or a move prepended passes
through other configurations, so an export checks the motion it writes, with the same
checks: :func:`joint_limit_failure` (position, velocity and acceleration limits of the robot,
at every sample) and :func:`opah.robot.arm_clearance` (certified, signed, every link and the
tool's capsules, against a margin). :func:`check_motion` runs both; the writers of
:mod:`opah.robot.export` call it when given a scene or a robot.

Units: m, rad, s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validate import positive
from ..errors import OpahError, OpahWarning
from ..scene.scene import as_scene
from .arm import ArmClearance, scene_arm_clearance

__all__ = [
    "MotionCheck",
    "MotionCheckError",
    "UncheckedMotionWarning",
    "check_motion",
    "joint_limit_failure",
]

#: Position slack (rad or m) of the limit check: the IK keeps the limits to 1e-12, and a
#: sample time-scaled by a law may round by a few ulp.
POSITION_TOLERANCE = 1e-9


class MotionCheckError(OpahError):
    """An exported motion that breaks a joint limit or does not keep the arm's margin.

    ``verdict``: the :class:`MotionCheck` that failed."""

    def __init__(self, message: str, verdict: MotionCheck | None = None):
        super().__init__(message)
        self.verdict = verdict


class UncheckedMotionWarning(OpahWarning):
    """A motion exported with ``check=False``: neither its joint limits nor its clearance
    were checked."""


def _first(mask: np.ndarray) -> tuple[int, int]:
    """(row, column) of the first True of a 2-D mask, earliest row first."""
    k, j = np.argwhere(mask)[0]
    return int(k), int(j)


def joint_limit_failure(
    traj, robot, *, kinds=("position", "velocity", "acceleration"), unit: float = 1.0
) -> str | None:
    """The first joint limit of ``robot`` that ``traj`` breaks, as a phrase, or None.

    ``kinds``: which of ``robot.lower``/``upper`` (position, within
    :data:`POSITION_TOLERANCE`), ``max_velocity`` and ``max_acceleration`` (|qd|, |qdd| at
    every sample, no tolerance: the time laws keep them after rounding) to check. ``unit``
    scales the positions quoted (e.g. 180/π for degrees). The trajectory's joints must be the
    robot's (names and count), else that is the failure.
    """
    if list(robot.joint_names) != list(traj.joint_names):
        return f"the trajectory's joints {traj.joint_names} are not the robot's {robot.joint_names}"
    t, q, tol = traj.t, traj.q, POSITION_TOLERANCE
    if "position" in kinds:
        out = (q < robot.lower - tol) | (q > robot.upper + tol)
        if out.any():
            k, j = _first(out)
            by = max(robot.lower[j] - q[k, j], q[k, j] - robot.upper[j])
            return (
                f"position limit of {traj.joint_names[j]} broken at t = {t[k]:.6g} s: "
                f"{q[k, j] * unit:.9g} outside [{robot.lower[j] * unit:.9g}, "
                f"{robot.upper[j] * unit:.9g}] by {by * unit:.3g}"
            )
    for kind, arr, lim, u in (
        ("velocity", traj.qd, robot.max_velocity, "rad/s"),
        ("acceleration", traj.qdd, robot.max_acceleration, "rad/s²"),
    ):
        if kind not in kinds:
            continue
        over = np.abs(arr) > lim
        if over.any():
            k, j = _first(over)
            return (
                f"{kind} limit of {traj.joint_names[j]} ({lim[j]:.6g} {u}) broken at "
                f"t = {t[k]:.3f} s: |{'qd' if kind == 'velocity' else 'qdd'}| "
                f"{abs(arr[k, j]):.6g} {u}, over by {abs(arr[k, j]) - lim[j]:.3g} {u}"
            )
    return None


@dataclass(frozen=True)
class MotionCheck:
    """The verdict of :func:`check_motion`.

    Attributes:
        limit: the first joint limit broken (a phrase), or None.
        clearance: the whole arm's :class:`~opah.robot.ArmClearance` against ``margin``
            (None when no scene was given).
        margin: the clearance (m) every link and tool capsule must keep, or None.
    """

    limit: str | None
    clearance: ArmClearance | None
    margin: float | None

    @property
    def ok(self) -> bool:
        """No joint limit broken and, with a scene, every capsule proved to keep the margin."""
        return self.limit is None and (self.clearance is None or bool(self.clearance.ok))

    def reason(self) -> str:
        """One line: what fails (the joint limit first), or what was proved."""
        if self.limit is not None:
            return self.limit
        if self.clearance is None:
            return "within the joint limits (whole arm not checked)"
        arm, margin = self.clearance, f"margin {(self.margin or 0.0) * 1e3:.1f} mm"
        if not arm.ok:
            why = arm.reason()
            return f"whole arm: {why}" + ("" if "margin" in why else f" ({margin})")
        # Rounded down to 0.1 mm: the figure quoted never exceeds what was proved.
        low = min(lc.lower_bound for lc in arm.links)
        return (
            f"within the joint limits, every link proved ≥ {math.floor(low * 1e4) / 10:.1f} mm "
            f"clear ({margin})"
        )


def check_motion(traj, robot, scene=None, margin: float = 0.0, placement=None) -> MotionCheck:
    """Checks the motion ``traj`` as it will be written.

    Args:
        traj: a :class:`~opah.robot.JointTrajectory` of ``robot``.
        robot: the :class:`~opah.robot.Robot` that runs it (with its tool: ``gen3(tool=...)``),
            whose position, velocity and acceleration limits are checked.
        scene: the obstacles (an :class:`opah.scene.Scene` or what
            :func:`opah.scene.as_scene` takes, scenario coordinates); None: limits only.
        margin: with a scene, the clearance (m, ≥ 0) every link and tool capsule must be
            proved to keep (:func:`opah.robot.arm_clearance` in margin mode; 0 rejects
            touching and entering).
        placement: scenario → base frame (default the trajectory's ``info["placement"]``).

    Returns:
        :class:`MotionCheck` (``ok``, ``reason()``). The clearance is not computed when a
        joint limit already fails.
    """
    if not all(hasattr(robot, a) for a in ("joint_names", "lower", "max_velocity")):
        raise OpahError(f"robot: expected an opah.robot.Robot, got {type(robot).__name__}")
    limit = joint_limit_failure(traj, robot)
    arm = None
    m = None
    if scene is not None:
        m = positive(margin, "margin", allow_zero=True, distance=True)
        if limit is None:
            arm = scene_arm_clearance(robot, traj, as_scene(scene), placement, margin=m)
    return MotionCheck(limit=limit, clearance=arm, margin=m)
