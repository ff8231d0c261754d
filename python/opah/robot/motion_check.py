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
import numbers
from dataclasses import dataclass

import numpy as np

from .._validate import positive
from ..errors import OpahError, OpahWarning
from ..scene.scene import as_scene
from .arm import ArmClearance, LinkClearance, scene_arm_clearance
from .placement import Placement
from .tool import Tool, tool_record

__all__ = [
    "MotionCheck",
    "MotionCheckError",
    "UncheckedMotionWarning",
    "check_motion",
    "checked_robot",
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
        tool: the tool of the robot checked (its name, or "no tool" for the bare flange).
        deepest: for a motion that fails the margin, the link that comes closest over the
            whole motion (min mode: measured within the tolerance, certified below), else
            None; the margin-mode ``clearance`` stops at the first failure found.
    """

    limit: str | None
    clearance: ArmClearance | None
    margin: float | None
    tool: str = "no tool"
    deepest: LinkClearance | None = None

    @property
    def ok(self) -> bool:
        """No joint limit broken and, with a scene, every capsule proved to keep the margin."""
        return self.limit is None and (self.clearance is None or bool(self.clearance.ok))

    def reason(self) -> str:
        """One line: what fails (the joint limit first), or what was proved."""
        tool = f"tool: {self.tool}"
        if self.limit is not None:
            return self.limit
        if self.clearance is None:
            return f"within the joint limits (whole arm not checked; {tool})"
        arm, margin = self.clearance, f"margin {(self.margin or 0.0) * 1e3:.1f} mm"
        if not arm.ok:
            deep = self.deepest
            if deep is not None and deep.distance < (self.margin or 0.0):
                first = arm.violation
                where = (
                    ""
                    if first is None
                    else f"; first found failing: {first.link} at t = {first.time:.3f} s"
                )
                return f"whole arm ({tool}): {_deepest(deep)} ({margin}{where})"
            why = arm.reason()
            return f"whole arm ({tool}): {why}" + ("" if "margin" in why else f" ({margin})")
        # Rounded down to 0.1 mm: the figure quoted never exceeds what was proved.
        low = min(lc.lower_bound for lc in arm.links)
        return (
            f"within the joint limits, every link proved ≥ {math.floor(low * 1e4) / 10:.1f} mm "
            f"clear (a certified lower bound, not the distance; {margin}; {tool})"
        )


def _deepest(lc: LinkClearance) -> str:
    """The closest approach of a link over the whole motion: measured (a configuration the
    motion visits), and the certified worst beside it."""
    ob = "" if lc.obstacle_index is None else f" obstacles[{lc.obstacle_index}]"
    d, low = lc.distance * 1e3, lc.lower_bound * 1e3
    if lc.distance < 0.0:
        # Depths rounded outward: the measured one down, the certified worst up.
        return (
            f"{lc.link} enters{ob} by {math.floor(-d * 10) / 10:.1f} mm at t = {lc.time:.3f} s "
            f"(the deepest measured; certified ≤ {math.ceil(-low * 10) / 10:.1f} mm)"
        )
    return (
        f"{lc.link} comes within {math.floor(d * 10) / 10:.1f} mm of{ob} at t = {lc.time:.3f} s "
        f"(the nearest measured; certified ≥ {math.floor(low * 10) / 10:.1f} mm)"
    )


def _tool_name(record: dict | None) -> str:
    return "no tool" if record is None else str(record.get("name", "tool"))


def checked_robot(traj, robot=None):
    """The robot a motion is checked on: ``robot``, default the Gen3 with the tool the
    trajectory records (``info["tool"]``, set by :func:`~opah.robot.path_motion` and the time
    laws; a trajectory that records none: the bare Gen3). A ``robot`` whose tool is not the
    recorded one raises :class:`MotionCheckError`: its capsules are not the arm's."""
    info = traj.info or {}
    if robot is None:
        from .model import gen3

        rec = info.get("tool")
        return gen3(tool=None if rec is None else Tool.from_dict(rec, 'info["tool"]'))
    if "tool" in info and tool_record(robot) != info["tool"]:
        raise MotionCheckError(
            f"robot: carries {_tool_name(tool_record(robot))}, but the trajectory was made "
            f'with {_tool_name(info["tool"])} (its info["tool"]): check it on the arm that '
            "runs it (robot=None takes the recorded tool)"
        )
    return robot


def checked_margin(margin) -> float:
    """``margin`` as metres (a real number, finite, ≥ 0), else OpahError naming it."""
    if isinstance(margin, (bool, np.bool_)) or not isinstance(margin, numbers.Real):
        raise OpahError(f"margin: expected a number of metres, got {margin!r}")
    return positive(margin, "margin", allow_zero=True, distance=True)


def checked_placement(placement):
    """``placement``: None or an :class:`~opah.robot.Placement`, else OpahError naming it."""
    if placement is not None and not isinstance(placement, Placement):
        raise OpahError(
            f"placement: expected None or an opah.robot.Placement, got {type(placement).__name__}"
        )
    return placement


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
        :class:`MotionCheck` (``ok``, ``reason()``, the ``tool`` checked). The clearance is
        not computed when a joint limit already fails. A motion that fails the margin is
        measured again over its whole length (``deepest``): the margin mode stops at the first
        failure, whose depth can be far below the worst.

    Raises:
        MotionCheckError: ``robot``'s tool is not the one the trajectory records
            (:func:`checked_robot`).
        OpahError: ``margin`` not a finite number ≥ 0 or ``placement`` not a Placement (with
            or without a scene).
    """
    if not all(hasattr(robot, a) for a in ("joint_names", "lower", "max_velocity")):
        raise OpahError(f"robot: expected an opah.robot.Robot, got {type(robot).__name__}")
    m = checked_margin(margin)
    placement = checked_placement(placement)
    robot = checked_robot(traj, robot)
    tool = _tool_name(tool_record(robot))
    limit = joint_limit_failure(traj, robot)
    if scene is None:
        return MotionCheck(limit=limit, clearance=None, margin=None, tool=tool)
    arm = deep = None
    if limit is None:
        obstacles = as_scene(scene)
        arm = scene_arm_clearance(robot, traj, obstacles, placement, margin=m)
        if not arm.ok:
            whole = scene_arm_clearance(robot, traj, obstacles, placement)
            deep = min(whole.links, key=lambda lc: lc.distance)
    return MotionCheck(limit=limit, clearance=arm, margin=m, tool=tool, deepest=deep)
