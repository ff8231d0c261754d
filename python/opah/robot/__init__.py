"""Joint-space motion of a serial arm (Kinova Gen3 by default) along an opah path.

- :func:`gen3`, :class:`Robot` (``Robot.from_urdf``): kinematics in the Rust core: ``fk``,
  ``jacobian``, ``ik`` (damped least squares along a path, seeded, limits, no 2π jumps);
- :class:`Placement`, :func:`placement_for`: scenario coordinates → robot base frame (the
  paper's examples' placements are in :mod:`opah.paper.placements`);
- :func:`trapezoidal` (trapveltraj-shaped), :func:`jerk_limited` (Ruckig), :func:`time_optimal`
  (TOPP-RA) → :class:`JointTrajectory` (t, q, qd, qdd), in :mod:`opah.robot.timing`; the
  curve → IK → joint path they time is :mod:`opah.robot.joint_path`;
- :func:`path_motion`: curve → joint trajectory in one call (what ``PlanResult`` uses);
  :class:`ToolOrientation`: hold the tool's axis (roll free) or whole rotation along it;
- :func:`arm_clearance`: continuous clearance of every link's collision capsules from a scene
  over a motion (:mod:`opah.robot.collision` for the geometry; Gen3 capsules from Kinova's
  collision meshes);
- :func:`check_motion`: what an export checks first (joint limits, whole-arm clearance);
- :mod:`opah.robot.export`: CSV, ROS 2 ``JointTrajectory`` YAML, Kortex pre-computed JSON.

Units: m, rad, s. Arrays: C-contiguous float64, points (n, 3).
"""

from .arm import ArmClearance, LinkClearance, arm_clearance, link_segments
from .collision import GEN3_COLLISION, CollisionCapsule
from .ik import IKSolution, solve_ik
from .joint_path import arc_length_points
from .joint_trajectory import JointTrajectory
from .model import GEN3_HOME, GEN3_MAX_ACCELERATION, GEN3_MOVEIT_ACCELERATION, Robot, gen3
from .motion import TIME_LAWS, path_motion
from .motion_check import MotionCheck, MotionCheckError, check_motion
from .orientation import ToolOrientation
from .placement import (
    Placement,
    find_placement,
    placement_for,
    register_placement,
    shipped_placement,
)
from .timing import jerk_limited, time_optimal, trapezoidal
from .tool import Tool, ToolCapsule
from .urdf import URDFError, URDFJoint, parse_urdf

__all__ = [
    "GEN3_COLLISION",
    "GEN3_HOME",
    "GEN3_MAX_ACCELERATION",
    "GEN3_MOVEIT_ACCELERATION",
    "TIME_LAWS",
    "ArmClearance",
    "CollisionCapsule",
    "IKSolution",
    "JointTrajectory",
    "LinkClearance",
    "MotionCheck",
    "MotionCheckError",
    "Placement",
    "Robot",
    "Tool",
    "ToolCapsule",
    "ToolOrientation",
    "URDFError",
    "URDFJoint",
    "arc_length_points",
    "arm_clearance",
    "check_motion",
    "find_placement",
    "gen3",
    "jerk_limited",
    "link_segments",
    "parse_urdf",
    "path_motion",
    "placement_for",
    "register_placement",
    "shipped_placement",
    "solve_ik",
    "time_optimal",
    "trapezoidal",
]
