"""Inverse kinematics along a path (the solver runs in the Rust core)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from .._core import ChainCore
from .._validate import as_array, finite, positive
from .._validate import points as _points
from ..errors import ArrayShapeError, OpahError, UnreachableError
from .orientation import ToolOrientation


class KinematicChain(Protocol):
    """What :func:`solve_ik` needs of a robot; :class:`opah.robot.Robot` is one."""

    @property
    def dof(self) -> int: ...
    @property
    def home(self) -> np.ndarray: ...
    @property
    def chain(self) -> ChainCore: ...
    def fk(self, q) -> np.ndarray: ...


@dataclass(frozen=True)
class IKSolution:
    """Joint solutions along a path.

    Attributes:
        q: (n, dof) joint positions (rad or m). Continuous joints are the representative
            nearest the previous solution (no 2π jumps), not reduced to (-π, π].
        error: (n,) position error ||fk(q)[:3, 3] - point|| (m).
        rot_error: (n,) orientation error (rad); zeros for position-only IK.
        iterations: (n,) damped-least-squares iterations per point (summed over subdivisions).
    """

    q: np.ndarray
    error: np.ndarray
    rot_error: np.ndarray
    iterations: np.ndarray
    options: dict = field(default_factory=dict, repr=False)

    def __len__(self) -> int:
        return self.q.shape[0]

    @property
    def max_jump(self) -> float:
        """Largest |Δq| of one joint between consecutive points (rad or m)."""
        return float(np.abs(np.diff(self.q, axis=0)).max()) if len(self) > 1 else 0.0


def solve_ik(
    robot: KinematicChain,
    points,
    orientation=None,
    q0=None,
    *,
    tol: float = 1e-9,
    rot_tol: float = 1e-9,
    max_iter: int = 100,
    max_jump: float = 0.25,
    max_subdivision: int = 6,
    damping: float = 1e-3,
    max_step: float = 0.3,
) -> IKSolution:
    """IK for every point of a path, each seeded with the previous solution.

    Args:
        robot: the arm.
        points: (n, 3) tool positions in the base frame (m), C-contiguous float64.
        orientation: None (position only, default); "fixed" (keep the tool rotation of fk(q0)
            at every point); a (3, 3) rotation for every point; (n, 3, 3), one per point; or a
            :class:`opah.robot.ToolOrientation` (or its dict): its rotation, or its axis for
            the tool's z axis with the roll free (``rot_error`` is then the axis's angle).
        q0: (dof,) seed and start configuration; default ``robot.home``.
        tol: position tolerance (m); rot_tol: orientation tolerance (rad).
        max_iter: iterations per target.
        max_jump: the largest allowed change of any joint between consecutive points (rad or
            m). A larger change first triggers subdivision of the Cartesian segment (tracked in
            2, 4, ... 2**max_subdivision pieces, keeping only the end); if the change remains,
            the point is reported unreachable ("joint jump"). Not applied to the first point,
            which is approached from fk(q0).
        damping: λ of the damped least squares (J Jᵀ + λ² I)⁻¹; max_step: per-iteration cap.

    Returns:
        :class:`IKSolution`.

    Raises:
        UnreachableError: naming the index of the first point not reached and why: out of
            reach (beyond the arm's reach from the shoulder), joint limit, singular, not
            converged, or joint jump. The exception also has ``.index`` and ``.reason``.
    """
    pts = _points(points, "points")
    dof = robot.dof
    q0 = robot.home if q0 is None else finite(as_array(q0, "q0"), "q0")
    if q0.shape != (dof,):
        raise ArrayShapeError(f"q0: expected shape ({dof},), got {q0.shape}")
    rotations = None
    if isinstance(orientation, Mapping):
        orientation = ToolOrientation.from_dict(orientation)
    if orientation is None:
        mode = "free"
    elif isinstance(orientation, ToolOrientation):
        if orientation.axis is not None:
            mode, rotations = "axis", np.array(orientation.axis)
        else:
            mode, rotations = "fixed", np.ascontiguousarray(orientation.rotation)[None]
    elif isinstance(orientation, str):
        if orientation != "fixed":
            raise OpahError(
                f"orientation: expected None, 'fixed' or rotation matrices, got {orientation!r}"
            )
        mode = "fixed"
        rotations = robot.fk(q0)[None, :3, :3].copy()
    else:
        rot = finite(as_array(orientation, "orientation"), "orientation")
        if rot.shape == (3, 3):
            mode, rotations = "fixed", rot[None]
        elif rot.ndim == 3 and rot.shape[1:] == (3, 3):
            if rot.shape[0] != pts.shape[0]:
                raise ArrayShapeError(
                    f"orientation: expected ({pts.shape[0]}, 3, 3), one per point, got {rot.shape}"
                )
            mode, rotations = "per_point", rot
        else:
            raise ArrayShapeError(f"orientation: expected (3, 3) or (n, 3, 3), got {rot.shape}")
        rotations = np.ascontiguousarray(rotations)
    for name, v in (
        ("tol", tol),
        ("rot_tol", rot_tol),
        ("max_jump", max_jump),
        ("max_step", max_step),
    ):
        positive(v, name)
    positive(damping, "damping", allow_zero=True)
    if int(max_iter) < 1 or int(max_subdivision) < 0:
        raise OpahError("max_iter must be ≥ 1 and max_subdivision ≥ 0")
    q, err, rerr, iters, index, reason = robot.chain.ik(
        pts,
        np.ascontiguousarray(q0),
        mode,
        rotations,
        float(tol),
        float(rot_tol),
        int(max_iter),
        float(max_jump),
        int(max_subdivision),
        float(damping),
        float(max_step),
    )
    if index is not None:
        p = pts[index]
        if isinstance(orientation, ToolOrientation):  # say what was held: the field to change
            reason = f"{reason} (orientation: holding the tool {orientation!r})"
        elif mode != "free":
            reason = f"{reason} (orientation: holding the tool's rotation, {mode})"
        raise UnreachableError(
            f"points[{index}] = ({p[0]:.6g}, {p[1]:.6g}, {p[2]:.6g}) m is unreachable: {reason}",
            index=int(index),  # for callers that map it back to t
            reason=reason,
        )
    opts = dict(tol=tol, rot_tol=rot_tol, max_iter=max_iter, max_jump=max_jump, orientation=mode)
    return IKSolution(q=q, error=err, rot_error=rerr, iterations=iters, options=opts)
