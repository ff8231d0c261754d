"""Joint trajectories in the forms an arm or ROS takes: CSV, ROS 2 YAML, Kortex JSON.

Each writer validates the trajectory first and raises :class:`ExportError` naming the limit or
field that is broken, so no file is written for a motion the receiver would reject; then it
checks the motion itself (the robot's joint limits and, given the scene, the whole arm's
clearance: :func:`opah.robot.check_motion`) and raises :class:`~opah.robot.MotionCheckError`
if it fails (``check=False`` skips that, with a warning). Files are
written atomically (a temporary file in the same folder, then renamed over the target): a
reader never sees half a file.

- :func:`to_csv`: one row per sample, SI units (t, q_*, qd_*, qdd_*).
- :func:`to_ros2_yaml`: a ``trajectory_msgs/msg/JointTrajectory`` as YAML (the form
  ``ros2 topic pub`` and ``rosidl``'s YAML loaders read).
- :func:`to_kortex`: the ``Base.PreComputedJointTrajectory`` message of Kinova's Kortex API
  (``PlayPreComputedJointTrajectory``), as JSON with the message's field names
  (``google.protobuf.json_format.Parse`` reads it into the Kortex Python API's message).
  Validated against the hard limits Kinova documents for it (:data:`KORTEX_LIMITS`).
"""

from __future__ import annotations

import json
import math
import os
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import _atomic
from ..errors import OpahError
from .motion_check import (
    MotionCheckError,
    UncheckedMotionWarning,
    check_motion,
    checked_margin,
    checked_placement,
    checked_robot,
    joint_limit_failure,
)

FORMATS = ("csv", "ros2", "kortex")


class ExportError(OpahError):
    """A trajectory that breaks a limit or a rule of the export format; the message names it."""


@dataclass(frozen=True)
class KortexLimits:
    """Hard limits of a Kortex pre-computed joint trajectory (all joints alike).

    Defaults are those of Kinova's documentation of ``PlayPreComputedJointTrajectory``
    (matlab_kortex, ``simplified_api/documentation/precomputed_joint_trajectories.md``):
    time stamps from 0.0 s every 1 ms, at most 30 s (30000 points), every joint within its
    position limits, |velocity| ≤ 50 °/s and |acceleration| ≤ 1 °/s² at every point, position
    continuity, and the first point equal to the arm's current position.

    The acceleration limit is as that page prints it, and it is far below every other Kinova
    source: ros_kortex's MoveIt ``hard_joint_limits.yaml`` (Gen3 7 DOF) gives 4.94 rad/s²
    (283 °/s²) for joints 1–4 and 9.5 rad/s² (544 °/s²) for joints 5–7, ros2_kortex's MoveIt
    configuration 8.6 rad/s² (493 °/s²), and Kinova's ROS 1 driver sends MoveIt-timed
    trajectories to this very call. Keep the default (the motion is then slow but within
    what the page states) or override it, e.g. ``KortexLimits(max_acceleration=283.0)``
    (``opah motion --max-accel 4.94``), once your arm's firmware is known to accept it.

    Units: s, °/s, °/s². Every field must be finite and > 0.
    """

    step: float = 0.001  # s between points
    max_duration: float = 30.0  # s
    max_points: int = 30000
    max_velocity: float = 50.0  # deg/s
    max_acceleration: float = 1.0  # deg/s²

    def __post_init__(self):
        for name in ("step", "max_duration", "max_points", "max_velocity", "max_acceleration"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise OpahError(f"KortexLimits.{name}: expected a number, got {v!r}")
            if not (math.isfinite(v) and v > 0):
                raise OpahError(f"KortexLimits.{name}: must be finite and > 0, got {v!r}")

    def radians(self) -> tuple[float, float]:
        """(max_velocity rad/s, max_acceleration rad/s²)."""
        return math.radians(self.max_velocity), math.radians(self.max_acceleration)


KORTEX_LIMITS = KortexLimits()


def atomic_write_text(path: str | os.PathLike, text: str) -> Path:
    """Writes ``text`` to ``path`` through a temporary file in the same folder and a rename
    (opah's one atomic writer, :mod:`opah._atomic`)."""
    return _atomic.write_text(path, text)


def _check_basic(traj, fmt: str) -> None:
    t, q, qd, qdd = traj.t, traj.q, traj.qd, traj.qdd
    m = t.shape[0]
    if m < 2:
        raise ExportError(f"{fmt}: the trajectory needs at least 2 points, got {m}")
    for name, arr in (("q", q), ("qd", qd), ("qdd", qdd)):
        if arr.shape != (m, len(traj.joint_names)):
            raise ExportError(
                f"{fmt}: {name} has shape {arr.shape}, expected ({m}, {len(traj.joint_names)})"
            )
        if not np.isfinite(arr).all():
            raise ExportError(f"{fmt}: {name} has non-finite values")
    if not np.isfinite(t).all() or not (np.diff(t) > 0).all():
        raise ExportError(f"{fmt}: time stamps must be finite and strictly increasing")
    if t[0] != 0.0:
        raise ExportError(f"{fmt}: the first time stamp must be 0, got {t[0]!r}")


def _check_positions(traj, robot, fmt: str, unit=1.0) -> None:
    if robot is None:
        return
    why = joint_limit_failure(traj, robot, kinds=("position",), unit=unit)
    if why is not None:
        raise ExportError(f"{fmt}: {why}")


def _check_motion(traj, fmt: str, robot, scene, margin, placement, check: bool) -> None:
    """The motion check of :func:`export` (``robot``: see
    :func:`~opah.robot.motion_check.checked_robot`), else
    :class:`~opah.robot.MotionCheckError`; with ``check=False`` an
    :class:`~opah.robot.motion_check.UncheckedMotionWarning` instead."""
    checked_margin(margin)
    checked_placement(placement)
    if not check:
        warnings.warn(
            f"{fmt}: check=False: the motion's joint limits and whole-arm clearance are not "
            "checked; do not run it on an arm before checking it",
            UncheckedMotionWarning,
            stacklevel=4,
        )
        return
    robot = checked_robot(traj, robot)
    verdict = check_motion(traj, robot, scene, margin, placement)
    if not verdict.ok:
        hint = "" if verdict.limit is None or robot.name != "gen3" else "; robot= if not a Gen3"
        raise MotionCheckError(
            f"{fmt}: the motion fails its check, nothing written: {verdict.reason()} "
            f"(check=False writes it anyway{hint})",
            verdict,
        )


def to_csv(
    traj,
    path: str | os.PathLike | None = None,
    *,
    robot=None,
    scene=None,
    margin: float = 0.0,
    placement=None,
    check: bool = True,
) -> str:
    """CSV text (columns t, q_<joint>…, qd_<joint>…, qdd_<joint>…; s, rad, rad/s, rad/s²),
    written to ``path`` when given. Validated: finite, strictly increasing times from 0; then
    the motion check (see :func:`export`)."""
    _check_basic(traj, "csv")
    _check_motion(traj, "csv", robot, scene, margin, placement, check)
    text = traj.to_csv()
    if path is not None:
        atomic_write_text(path, text)
    return text


def _yaml_float(v: float) -> str:
    # YAML 1.1 readers (PyYAML) take "1e-05" for a string: keep a dot in the mantissa.
    s = repr(float(v))
    if "e" in s and "." not in s.split("e")[0]:
        m, e = s.split("e")
        s = f"{m}.0e{e}"
    return s


def _yaml_list(row) -> str:
    return "[" + ", ".join(_yaml_float(v) for v in row) + "]"


def to_ros2_yaml(
    traj,
    path: str | os.PathLike | None = None,
    *,
    robot=None,
    frame_id: str = "",
    scene=None,
    margin: float = 0.0,
    placement=None,
    check: bool = True,
) -> str:
    """A ``trajectory_msgs/msg/JointTrajectory`` as YAML: ``header`` (stamp 0, ``frame_id``),
    ``joint_names`` and one point per sample with ``positions`` (rad), ``velocities``
    (rad/s), ``accelerations`` (rad/s²), ``effort`` (empty) and ``time_from_start``
    {sec, nanosec}. Times are rounded to the nanosecond and must stay strictly increasing.
    Written to ``path`` when given; returns the text. The motion check first (see
    :func:`export`)."""
    _check_basic(traj, "ros2")
    _check_motion(traj, "ros2", robot, scene, margin, placement, check)
    ns = np.round(traj.t * 1e9).astype(np.int64)
    if not (np.diff(ns) > 0).all():
        k = int(np.argmin(np.diff(ns)))
        raise ExportError(
            f"ros2: time_from_start of points {k} and {k + 1} are equal to the nanosecond"
        )
    names = ", ".join(json.dumps(n) for n in traj.joint_names)
    lines = [
        "header:",
        "  stamp: {sec: 0, nanosec: 0}",
        f"  frame_id: {json.dumps(frame_id)}",
        f"joint_names: [{names}]",
        "points:",
    ]
    for k in range(len(traj.t)):
        sec, nsec = divmod(int(ns[k]), 1_000_000_000)
        lines += [
            f"- positions: {_yaml_list(traj.q[k])}",
            f"  velocities: {_yaml_list(traj.qd[k])}",
            f"  accelerations: {_yaml_list(traj.qdd[k])}",
            "  effort: []",
            f"  time_from_start: {{sec: {sec}, nanosec: {nsec}}}",
        ]
    text = "\n".join(lines) + "\n"
    if path is not None:
        atomic_write_text(path, text)
    return text


#: Options named in a refusal: what would make the motion fit.
_KORTEX_HELP = (
    "the time-optimal law at 1 ms (the default of `opah motion --format kortex`, without "
    "--law) is the fastest within these limits; --max-accel or KortexLimits raise the "
    "acceleration limit if your arm accepts more"
)


def _float32_limit(values: np.ndarray, limit: float) -> np.ndarray:
    """Where the float32 values the message carries exceed ``limit`` (no tolerance)."""
    return np.abs(values.astype(np.float32).astype(np.float64)) > limit


def check_kortex(traj, robot=None, limits: KortexLimits = KORTEX_LIMITS) -> None:
    """Raises :class:`ExportError` naming the first Kortex hard limit the trajectory breaks
    (see :class:`KortexLimits`), the joint, the time and the option that would help.

    Checked as the message carries the values (float32): the joint count and names of
    ``robot`` (default the Gen3 with the trajectory's recorded tool,
    :func:`~opah.robot.motion_check.checked_robot`) and its position limits; at most
    ``max_points`` points and ``max_duration`` s; every time stamp the float32 nearest to
    k × ``step`` (the best float32 can do: consecutive stamps then differ from 1 ms by at
    most one float32 spacing, 1.9 µs at 30 s); |velocity| and |acceleration| within the limits
    after rounding to float32; no step moving a joint farther than the velocity limit allows.
    """
    robot = checked_robot(traj, robot)
    _check_basic(traj, "kortex")
    if traj.q.shape[1] != robot.dof:
        raise ExportError(
            f"kortex: the trajectory has {traj.q.shape[1]} joints, the {robot.name} has {robot.dof}"
        )
    t = traj.t
    m = len(t)
    if m > limits.max_points or t[-1] > limits.max_duration + 0.5 * limits.step:
        raise ExportError(
            f"kortex: {m} points ({t[-1]:.3f} s); a pre-computed trajectory has at most "
            f"{limits.max_points} points ({limits.max_duration:g} s): {_KORTEX_HELP}"
        )
    want = (np.arange(m, dtype=np.float64) * limits.step).astype(np.float32)
    got = t.astype(np.float32)
    bad = np.nonzero(got != want)[0]
    if bad.size:
        k = int(bad[0])
        raise ExportError(
            f"kortex: time stamp {k} is {float(got[k])!r} s as float32, not the float32 "
            f"nearest {k} × {limits.step:g} s; Kortex takes a point every {limits.step:g} s "
            f"(make the motion with dt={limits.step:g})"
        )
    _check_positions(traj, robot, "kortex", unit=180.0 / math.pi)
    deg = 180.0 / math.pi
    ang = (traj.q * deg).astype(np.float32).astype(np.float64)
    out = (ang < robot.lower * deg) | (ang > robot.upper * deg)
    if out.any():
        k, j = (int(x) for x in np.argwhere(out)[0])
        raise ExportError(
            f"kortex: position limit of {traj.joint_names[j]} broken at t = {t[k]:.6g} s: "
            f"{ang[k, j]:.9g}° (as float32) outside [{robot.lower[j] * deg:.9g}, "
            f"{robot.upper[j] * deg:.9g}]°"
        )
    for name, arr, lim, unit in (
        ("velocity", traj.qd * deg, limits.max_velocity, "°/s"),
        ("acceleration", traj.qdd * deg, limits.max_acceleration, "°/s²"),
    ):
        over = _float32_limit(arr, lim)
        if over.any():
            k, j = (int(x) for x in np.argwhere(over)[0])
            raise ExportError(
                f"kortex: {name} limit {lim:g} {unit} broken by {traj.joint_names[j]} at "
                f"t = {t[k]:.3f} s (|{name}| {abs(arr[k, j]):.6g} {unit}): {_KORTEX_HELP}"
            )
    # Position continuity: no step moves a joint farther than the velocity limit allows
    # (plus two float32 spacings of the angles, the rounding of the message).
    jump = np.abs(np.diff(ang, axis=0))
    slack = 2.0 * np.spacing(np.abs(ang[1:]).astype(np.float32)).astype(np.float64)
    over = jump > limits.max_velocity * limits.step + slack
    if over.any():
        k, j = (int(x) for x in np.argwhere(over)[0])
        raise ExportError(
            f"kortex: position continuity broken: {traj.joint_names[j]} moves {jump[k, j]:.6g}° "
            f"between t = {t[k]:.3f} s and {t[k + 1]:.3f} s (≤ "
            f"{limits.max_velocity * limits.step:g}° per step): {_KORTEX_HELP}"
        )


def kortex_message(traj) -> dict:
    """The ``PreComputedJointTrajectory`` message as a dict (degrees, seconds)."""
    deg = 180.0 / math.pi
    return {
        "mode": "TRAJECTORY_CONTINUITY_MODE_POSITION",
        "trajectory_elements": [
            {
                "joint_angles": (traj.q[k] * deg).tolist(),
                "joint_speeds": (traj.qd[k] * deg).tolist(),
                "joint_accelerations": (traj.qdd[k] * deg).tolist(),
                "time_from_start": float(traj.t[k]),
            }
            for k in range(len(traj.t))
        ],
    }


def to_kortex(
    traj,
    path: str | os.PathLike | None = None,
    *,
    robot=None,
    limits: KortexLimits = KORTEX_LIMITS,
    scene=None,
    margin: float = 0.0,
    placement=None,
    check: bool = True,
) -> str:
    """The Kortex ``PreComputedJointTrajectory`` (``mode`` position continuity;
    ``trajectory_elements`` with ``joint_angles`` (°), ``joint_speeds`` (°/s),
    ``joint_accelerations`` (°/s²), ``time_from_start`` (s)) as JSON, after
    :func:`check_kortex` against ``robot`` (default the Gen3) and ``limits``.

    Continuous joints keep their unwrapped angle (no 360° jumps). Kortex requires the first
    point to equal the arm's current position: start the motion where the arm is
    (``opah motion --from Q0`` prepends a move from a given configuration). After the Kortex
    checks, the motion check (see :func:`export`): ``robot``'s own joint limits (the Gen3's
    by default: raising ``KortexLimits.max_acceleration`` beyond them needs a robot that
    allows it too, ``gen3(max_acceleration=...)``) and, with ``scene``, the whole arm's
    ``margin``. Then written to ``path`` when given; returns the text."""
    check_kortex(traj, robot, limits)
    _check_motion(traj, "kortex", robot, scene, margin, placement, check)
    text = json.dumps(kortex_message(traj), separators=(",", ":")) + "\n"
    if path is not None:
        atomic_write_text(path, text)
    return text


def render(
    traj,
    fmt: str,
    *,
    robot=None,
    limits: KortexLimits = KORTEX_LIMITS,
    scene=None,
    margin: float = 0.0,
    placement=None,
    check: bool = True,
) -> str:
    """The validated text of ``traj`` in ``fmt`` ("csv", "ros2" or "kortex"), not written;
    arguments as :func:`export`."""
    return export(
        traj,
        None,
        fmt,
        robot=robot,
        limits=limits,
        scene=scene,
        margin=margin,
        placement=placement,
        check=check,
    )


def export(
    traj,
    path,
    fmt: str,
    *,
    robot=None,
    limits: KortexLimits = KORTEX_LIMITS,
    scene=None,
    margin: float = 0.0,
    placement=None,
    check: bool = True,
) -> str:
    """Writes ``traj`` to ``path`` (None: only returns the text) in ``fmt`` ("csv", "ros2" or
    "kortex"; ``limits`` for "kortex"), after that format's validation and the motion check.

    The motion check (:func:`opah.robot.check_motion`) is of the motion as written, whatever
    law, points, tool or prepended move made it: every sample within ``robot``'s position,
    velocity and acceleration limits (default the Gen3 with the tool the trajectory records in
    ``info["tool"]``, as :func:`~opah.robot.path_motion` and the time laws do; a ``robot``
    whose tool is not that one is refused, see
    :func:`~opah.robot.motion_check.checked_robot`; give ``robot=`` for another arm or other
    limits); with ``scene`` (scenario coordinates, e.g. a plan's
    ``result.scenario.obstacles``; ``placement`` maps it into the base frame, default the
    trajectory's ``info["placement"]``, else :class:`~opah.robot.Placement`'s default)
    every link and tool capsule of ``robot`` proved to keep ``margin`` metres, ≥ 0, over the
    whole motion (:func:`opah.robot.arm_clearance` in margin mode: certified, continuous
    between samples, signed; margin 0 rejects touching). Without ``scene`` the whole arm is
    not checked: only the caller knows the cell. A motion that fails raises
    :class:`~opah.robot.MotionCheckError` naming the tool checked, the joint or link, the time
    and by how much (for the whole arm, the deepest measured penetration over the whole
    motion and its certified bound, and where the check first failed); nothing is written.
    ``margin`` (a number ≥ 0) and ``placement`` (None or a Placement) are checked with or
    without ``scene``. ``check=False`` skips the check (an
    :class:`~opah.robot.motion_check.UncheckedMotionWarning` says so): unsafe, for inspection
    only. The format's own rules (Kortex's limits, ROS 2's nanoseconds) are always checked.
    """
    kw = {"scene": scene, "margin": margin, "placement": placement, "check": check}
    if fmt == "csv":
        return to_csv(traj, path, robot=robot, **kw)
    if fmt == "ros2":
        return to_ros2_yaml(traj, path, robot=robot, **kw)
    if fmt == "kortex":
        return to_kortex(traj, path, robot=robot, limits=limits, **kw)
    raise OpahError(f"format: expected one of {FORMATS}, got {fmt!r}")
