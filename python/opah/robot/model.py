"""Serial robot arms: :class:`Robot` (any URDF chain) and :func:`gen3` (Kinova Gen3, 7 DOF)."""

from __future__ import annotations

import math
import os
from importlib import resources
from typing import Any

import numpy as np

from .. import _core
from .._validate import as_array, finite
from ..errors import ArrayShapeError, OpahError
from .collision import GEN3_COLLISION, CollisionCapsule
from .ik import IKSolution, solve_ik
from .urdf import URDFJoint, parse_collision, parse_urdf

#: Kinova Gen3 home pose (rad): (0, 15, 180, -130, 0, 55, 90) degrees.
GEN3_HOME = np.radians([0.0, 15.0, 180.0, -130.0, 0.0, 55.0, 90.0])
#: Acceleration limits of the Gen3 joints (rad/s²): 4.94 for joints 1–4 and 9.5 for joints
#: 5–7, Kinova's ros_kortex MoveIt configuration
#: ``kortex_move_it_config/gen3_move_it_config/config/7dof/hard_joint_limits.yaml``
#: (``max_acceleration`` of each joint).
GEN3_MAX_ACCELERATION = np.array([4.94, 4.94, 4.94, 4.94, 9.5, 9.5, 9.5])
#: The 8.6 rad/s² of every joint in ros2_kortex's MoveIt configuration, an alternative:
#: ``gen3(max_acceleration=GEN3_MOVEIT_ACCELERATION)``.
GEN3_MOVEIT_ACCELERATION = 8.6


#: Joint velocity, acceleration and jerk limits a caller gives must lie in this range (rad/s,
#: rad/s², rad/s³, or m/s… for prismatic joints). A real arm's are within 1e-2…1e3, and 1e7
#: is how tests say "no jerk limit"; beyond the range the time laws leave float64's range.
JOINT_LIMIT_RANGE = (1e-6, 1e8)


def check_joint_limits(arr: np.ndarray, name: str) -> np.ndarray:
    """``arr`` (dof,) finite limits, each in :data:`JOINT_LIMIT_RANGE`, or an OpahError."""
    lo, hi = JOINT_LIMIT_RANGE
    if (arr <= 0).any():
        raise OpahError(f"{name}: every limit must be > 0, got {arr}")
    if ((arr < lo) | (arr > hi)).any():
        raise OpahError(f"{name}: every limit must be in [{lo:g}, {hi:g}], got {arr}")
    return arr


def _per_joint(value, n: int, name: str, default: np.ndarray) -> np.ndarray:
    """A (n,) array of positive limits from None (default), a scalar or a sequence."""
    if value is None:
        return default.copy()
    arr = finite(as_array(value, name), name)
    if np.ndim(value) == 0:  # a scalar: the same limit for every joint
        arr = np.full(n, float(np.reshape(arr, -1)[0]))
    if arr.shape != (n,):
        raise ArrayShapeError(f"{name}: expected a number or shape ({n},), got {arr.shape}")
    return np.ascontiguousarray(check_joint_limits(arr, name))


class Robot:
    """A serial arm: moving joints (revolute, continuous, prismatic) and fixed joints.

    Kinematics run in the Rust core. Units: m, rad, s. Arrays: C-contiguous float64.

    Attributes:
        name: the robot's name.
        joint_names, joint_types: the moving joints in order from the base.
        dof: number of moving joints.
        lower, upper: (dof,) position limits; ∓inf for continuous joints.
        max_velocity, max_acceleration: (dof,) limits (rad/s, rad/s² or m/s, m/s²); inf where
            not known (a URDF has no acceleration limits: pass ``max_acceleration``).
        home: (dof,) default IK seed and start pose.
        reach: (center (3,), radius): every reachable tool position lies in this ball.
        collision: :class:`~opah.robot.collision.CollisionCapsule` objects of the links
            (frame 0 = base, i = after moving joint i), for :func:`opah.robot.arm_clearance`.
        collision_skipped: links whose URDF collision geometry is a mesh (not read).
        tool: the :class:`opah.robot.Tool` on the flange (:func:`gen3`'s ``tool``), or None.
    """

    tool: Any = None

    def __init__(
        self,
        joints: list[URDFJoint],
        *,
        name: str = "",
        home=None,
        max_velocity=None,
        max_acceleration=None,
        position_limits=None,
        collision=None,
        collision_skipped=(),
    ):
        joints = list(joints)
        moving = [j for j in joints if j.type != "fixed"]
        n = len(moving)
        if n == 0:
            raise OpahError("joints: the chain has no moving joint")
        lower = np.array([j.lower for j in moving], dtype=float)
        upper = np.array([j.upper for j in moving], dtype=float)
        types = [j.type for j in moving]
        if position_limits is not None:
            lim = as_array(position_limits, "position_limits")
            if lim.shape != (n, 2) or np.isnan(lim).any():
                raise ArrayShapeError(
                    f"position_limits: expected shape ({n}, 2) of (lower, upper) without NaN "
                    f"(±inf for none), got {lim.shape}"
                )
            if (lim[:, 0] > lim[:, 1]).any():
                raise OpahError("position_limits: a lower limit exceeds its upper limit")
            lower, upper = lim[:, 0].copy(), lim[:, 1].copy()
            for i in range(n):
                unbounded = math.isinf(lower[i]) and math.isinf(upper[i])
                if types[i] in ("revolute", "continuous"):
                    types[i] = "continuous" if unbounded else "revolute"
        kinds, k = [], 0
        for j in joints:
            if j.type == "fixed":
                kinds.append("fixed")
            else:
                kinds.append(types[k])
                k += 1
        self.name = name
        self.joints = joints
        self.joint_names = [j.name for j in moving]
        self.joint_types = types
        self.dof = n
        self.lower, self.upper = lower, upper
        big = 1e300  # the core wants finite numbers; continuous joints ignore them
        lo = np.zeros(len(joints))
        hi = np.zeros(len(joints))
        k = 0
        for i, j in enumerate(joints):
            if j.type != "fixed":
                lo[i] = max(lower[k], -big)
                hi[i] = min(upper[k], big)
                k += 1
        self._core = _core.ChainCore(
            kinds,
            np.array([j.xyz for j in joints], dtype=float),
            np.array([j.rpy for j in joints], dtype=float),
            np.array([j.axis for j in joints], dtype=float),
            lo,
            hi,
        )
        self.max_velocity = _per_joint(
            max_velocity, n, "max_velocity", np.array([j.velocity for j in moving], dtype=float)
        )
        self.max_acceleration = _per_joint(
            max_acceleration, n, "max_acceleration", np.full(n, np.inf)
        )
        if home is None:
            home = np.clip(np.zeros(n), lower, upper)  # zero, or the nearest limit
        home = finite(as_array(home, "home"), "home")
        if home.shape != (n,):
            raise ArrayShapeError(f"home: expected shape ({n},), got {home.shape}")
        self.home = np.ascontiguousarray(home)
        caps = tuple(collision or ())
        for c in caps:
            if not isinstance(c, CollisionCapsule):
                raise OpahError(f"collision: expected CollisionCapsule objects, got {c!r}")
            if not 0 <= c.frame <= n:
                raise OpahError(
                    f"collision: capsule of {c.link!r} has frame {c.frame}, not in 0..{n}"
                )
        self.collision = caps
        self.collision_skipped = tuple(collision_skipped)
        self._overrides = dict(
            home=home,
            max_velocity=max_velocity,
            max_acceleration=max_acceleration,
            position_limits=position_limits,
            collision=caps,
            collision_skipped=self.collision_skipped,
        )

    @classmethod
    def from_urdf(
        cls,
        path: str | os.PathLike,
        *,
        tip: str | None = None,
        home=None,
        max_velocity=None,
        max_acceleration=None,
        position_limits=None,
    ) -> Robot:
        """The chain of a URDF file from its root link to ``tip`` (default the only leaf).

        Velocity limits come from the URDF's <limit velocity>; acceleration limits are not a
        URDF field (inf unless given). Every limit can be overridden. Primitive
        ``<collision>`` geometry (sphere, capsule, cylinder, box) of the chain's links becomes
        ``collision`` capsules (see :mod:`opah.robot.collision`); mesh geometry is listed in
        ``collision_skipped``.
        """
        name, joints = parse_urdf(path, tip=tip)
        capsules, skipped = parse_collision(path, joints)
        return cls(
            joints,
            name=name,
            home=home,
            max_velocity=max_velocity,
            max_acceleration=max_acceleration,
            position_limits=position_limits,
            collision=capsules,
            collision_skipped=skipped,
        )

    @property
    def chain(self) -> _core.ChainCore:
        """The core's kinematic chain that FK, the Jacobians and IK run on."""
        return self._core

    @property
    def reach(self) -> tuple[np.ndarray, float]:
        return self._core.reach

    def joint_rows(self, q) -> tuple[np.ndarray, bool]:
        """(q as C-contiguous (n, dof) rows, was it one (dof,) row?); checks shape and finiteness."""
        arr = finite(as_array(q, "q"), "q")
        single = arr.ndim == 1
        arr2 = arr[None, :] if single else arr
        if arr2.ndim != 2 or arr2.shape[1] != self.dof:
            raise ArrayShapeError(
                f"q: expected shape ({self.dof},) or (n, {self.dof}), got {arr.shape}"
            )
        return np.ascontiguousarray(arr2), single

    def fk(self, q) -> np.ndarray:
        """Tool pose(s) in the base frame: (4, 4) for q of shape (dof,), (n, 4, 4) for (n, dof)."""
        q2, single = self.joint_rows(q)
        out = self._core.fk(q2)
        return out[0] if single else out

    def positions(self, q) -> np.ndarray:
        """Tool positions (m): (3,) for (dof,), (n, 3) for (n, dof)."""
        return np.ascontiguousarray(self.fk(q)[..., :3, 3])

    def jacobian(self, q) -> np.ndarray:
        """Geometric Jacobian in the base frame: (6, dof) for q (dof,), (n, 6, dof) for (n, dof).

        Rows 0–2: linear velocity of the tool origin (m/s per joint rate); rows 3–5: angular
        velocity (rad/s per joint rate). ``jacobian(q)[:3]`` is the position Jacobian.
        """
        q2, single = self.joint_rows(q)
        return self._core.jacobian(q2[0]) if single else self._core.jacobians(q2)

    def ik(self, points, orientation=None, q0=None, **options) -> IKSolution:
        """Inverse kinematics along a path; see :func:`opah.robot.ik.solve_ik` for the options.

        points (n, 3) in the base frame (m); orientation None (position only) | "fixed" |
        (3, 3) | (n, 3, 3); q0 (dof,) the seed, default ``home``. Returns an
        :class:`IKSolution` (``.q`` (n, dof), ``.error``, ``.iterations``); an unreachable point
        raises :class:`opah.UnreachableError` naming its index and why.
        """
        return solve_ik(self, points, orientation, q0, **options)

    def within_limits(self, q, slack: float = 0.0) -> bool:
        """True when every row of q (n, dof) or (dof,) lies within the position limits."""
        q2, _ = self.joint_rows(q)
        return bool(((q2 >= self.lower - slack) & (q2 <= self.upper + slack)).all())

    def __repr__(self) -> str:
        return f"Robot({self.name!r}, dof={self.dof}, joints={self.joint_names})"

    def __reduce__(self):
        # From the joints and the constructor's overrides; the Rust chain is rebuilt.
        return (_rebuild_robot, (self.joints, self.name, self._overrides))


def _rebuild_robot(joints, name, overrides) -> Robot:
    """Unpickles a Robot (see Robot.__reduce__)."""
    return Robot(joints, name=name, **overrides)


def gen3(
    *,
    max_velocity=None,
    max_acceleration=GEN3_MAX_ACCELERATION,
    position_limits=None,
    home=None,
    tool=None,
) -> Robot:
    """The Kinova Gen3 7-DOF arm of docs/design.md §5, loaded from ``opah/data/gen3.urdf``.

    ``tool``: None (the bare flange), ``"robotiq_2f85"`` (:meth:`opah.robot.Tool.robotiq_2f85`,
    the Gen3's usual gripper) or a :class:`opah.robot.Tool` mounted on the flange:
    the chain then ends at the tool's TCP (forward kinematics, IK, the time laws and every
    path follow the TCP) and its capsules join the links' for ``arm_clearance``.

    Limits: joints 2, 4, 6 revolute, ±2.24, ±2.57, ±2.09 rad (±128.3°, ±147.3°, ±119.7°);
    joints 1, 3, 5, 7 continuous. The position limits are the tightest a Kinova source
    documents (a limit must be safe): the ``<limit lower upper>`` of the 7-DOF Gen3 in
    Kinovarobotics/ros_kortex ``kortex_description/arms/gen3/7dof/urdf/gen3_macro.xacro`` (and
    the ``GEN3-7DOF*_URDF_*.urdf`` files beside it; commit d8f9cc38, "Fix joint limits
    pertaining to Gen3 Manuals", which set them from the Gen3 user guide, was 2.41 / 2.66 /
    2.23) and in Kinovarobotics/ros2_kortex ``kortex_description/arms/gen3/7dof/urdf/
    gen3_macro.xacro`` (commit 7e0ac342, "as per the values in the User Guides"). Wider values
    in Kinova's files: ros2_kortex ``kortex.ros2_control.xacro`` (command-interface min/max)
    and ``robots/gen3_2f85.urdf`` give ±2.41, ±2.66, ±2.23 rad. See docs/arm.md.
    Velocity 1.3963 rad/s (joints 1–4) and
    1.2218 rad/s (5–7), the ``<limit velocity>`` of Kinova's URDF; acceleration 4.94 rad/s²
    (joints 1–4) and 9.5 rad/s² (5–7), Kinova's ``hard_joint_limits.yaml``
    (:data:`GEN3_MAX_ACCELERATION`; ``max_acceleration=GEN3_MOVEIT_ACCELERATION`` gives
    ros2_kortex MoveIt's 8.6 rad/s²). Each can be overridden: ``max_velocity`` and
    ``max_acceleration`` as a number or (7,), ``position_limits`` as (7, 2) with ±inf for a
    continuous joint. ``home`` defaults to (0, 15, 180, -130, 0, 55, 90) degrees, where the
    tool is at ≈ (0.456, 0.001, 0.434) m. ``collision``: one capsule per link, containing
    Kinova's collision meshes (:data:`opah.robot.collision.GEN3_COLLISION`).
    """
    path = resources.files("opah").joinpath("data").joinpath("gen3.urdf")
    with resources.as_file(path) as p:
        name, joints = parse_urdf(p)
    collision: tuple[CollisionCapsule, ...] = GEN3_COLLISION
    if tool is not None:
        from .tool import TOOLS, Tool

        if isinstance(tool, str) and tool in TOOLS:
            tool = Tool.robotiq_2f85()
        if not isinstance(tool, Tool):
            raise OpahError(
                f"tool: expected None, one of {list(TOOLS)} or an opah.robot.Tool, got {tool!r}"
            )
        joints, collision = tool.fit(joints, collision)
    robot = Robot(
        joints,
        name=name,
        home=GEN3_HOME if home is None else home,
        max_velocity=max_velocity,
        max_acceleration=max_acceleration,
        position_limits=position_limits,
        collision=collision,
    )
    # Kept so that what is built on this arm (a plan's arm stage, its result file) can say
    # which tool it carried.
    robot.tool = tool
    return robot
