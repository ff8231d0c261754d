"""The tool's orientation along a path: a whole rotation held, or a tool axis with the roll free.

A shelf-picking cell wants the gripper to point into the shelf all the way in and out, not to
tilt as position-only IK lets it (a 7-DOF arm following only the TCP's position keeps 4
degrees of freedom, and the wrist then drifts towards the boards). :class:`ToolOrientation`
says what is held, in the robot's base frame:

- ``axis``: the tool's z axis (the TCP frame's; for the Robotiq 2F-85 the direction from the
  flange to the fingertips) along a unit vector; the roll about it is free, so IK keeps one
  degree of freedom more than with a whole rotation (5 equations instead of 6);
- ``rotation``: the whole TCP frame, a (3, 3) rotation.

IK solves it exactly (to ``rot_tol``); ``tolerance_rad`` (radians: the unit is in the name, as
in files; the CLI's ``--tool-axis-tolerance-deg`` takes degrees) is how far the *timed* motion may
leave it between IK points: :func:`opah.robot.path_motion` measures the angle at every
trajectory sample and, for the waypoint time laws (whose joint-linear segments turn the tool
between waypoints), adds waypoints until it holds.

Example:
    >>> from opah.robot import ToolOrientation
    >>> o = ToolOrientation(axis=(1, 0, 0), tolerance_rad=0.02)
    >>> o
    ToolOrientation(axis=(1.0, 0.0, 0.0), tolerance_rad=0.02)
    >>> o.to_dict()
    {'tolerance_rad': 0.02, 'axis': [1.0, 0.0, 0.0]}
    >>> ToolOrientation.from_dict(o.to_dict()) == o
    True
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from .._validate import as_array, finite
from ..errors import ArrayShapeError, OpahError

__all__ = ["DEFAULT_ORIENTATION_TOLERANCE", "ToolOrientation"]

#: The default ``tolerance_rad``: 2° (rad).
DEFAULT_ORIENTATION_TOLERANCE = math.radians(2.0)


def ambiguous_tolerance(prefix: str = "") -> str:
    """The one-line refusal of a ``tolerance`` field without its unit."""
    return (
        f"{prefix}tolerance: the unit is ambiguous; write {prefix}tolerance_rad (radians; "
        "e.g. 0.0349066 for 2°)"
    )


#: How far from unit length an axis, or from orthonormal a rotation, may be.
_UNIT_SLACK = 1e-6


class ToolOrientation:
    """The orientation the TCP keeps along the path (base frame).

    Args:
        axis: (3,) unit vector: the tool's z axis points along it; roll free.
        rotation: (3, 3) rotation matrix (columns: the TCP frame's axes in the base frame).
        tolerance_rad: the largest angle (rad) the timed motion may leave it by, in (0, π/2];
            default 2°. (``tolerance``, without its unit, is refused: its unit was ambiguous
            beside the CLI's degrees.)

    Exactly one of ``axis`` and ``rotation``. A bad value raises :class:`opah.OpahError`
    naming the field (``prefix`` is put before the field's name, e.g. ``"orientation."``).
    """

    def __init__(
        self,
        axis=None,
        rotation=None,
        tolerance_rad: float = DEFAULT_ORIENTATION_TOLERANCE,
        *,
        prefix: str = "",
        tolerance=None,
    ):
        if tolerance is not None:
            raise OpahError(ambiguous_tolerance(prefix))
        if (axis is None) == (rotation is None):
            raise OpahError(
                f"{prefix.rstrip('.') or 'orientation'}: give exactly one of axis and rotation"
            )
        self.axis: tuple[float, float, float] | None = None
        self.rotation: np.ndarray | None = None
        if axis is not None:
            name = prefix + "axis"
            a = finite(as_array(axis, name), name)
            if a.shape != (3,):
                raise ArrayShapeError(f"{name}: expected 3 numbers, got shape {a.shape}")
            big = float(np.abs(a).max())
            norm = float(np.linalg.norm(a / big)) * big if big > 0 else 0.0  # no overflow
            if abs(norm - 1.0) > _UNIT_SLACK:
                raise OpahError(f"{name}: expected a unit vector, its length is {norm:.9g}")
            a = a / norm
            self.axis = (float(a[0]), float(a[1]), float(a[2]))
        else:
            name = prefix + "rotation"
            r = finite(as_array(rotation, name), name)
            if r.shape != (3, 3):
                raise ArrayShapeError(f"{name}: expected shape (3, 3), got {r.shape}")
            ortho = float(np.abs(r.T @ r - np.eye(3)).max())
            if ortho > _UNIT_SLACK or abs(np.linalg.det(r) - 1.0) > _UNIT_SLACK:
                raise OpahError(
                    f"{name}: not a rotation matrix (orthonormal with determinant +1, within 1e-6)"
                )
            self.rotation = np.array(r, dtype=np.float64)  # a copy: the caller's may change
            self.rotation.flags.writeable = False
        name = prefix + "tolerance_rad"
        if isinstance(tolerance_rad, (str, bytes, complex)):
            raise OpahError(f"{name}: expected an angle in rad, got {tolerance_rad!r}")
        try:
            tol = float(tolerance_rad)
        except (TypeError, ValueError):
            raise OpahError(f"{name}: expected an angle in rad, got {tolerance_rad!r}") from None
        if isinstance(tolerance_rad, bool) or not (0.0 < tol <= math.pi / 2):
            raise OpahError(f"{name}: expected an angle in (0, π/2] rad, got {tolerance_rad!r}")
        self.tolerance_rad = tol

    @property
    def mode(self) -> str:
        """ "axis" or "rotation"."""
        return "axis" if self.axis is not None else "rotation"

    def deviation(self, frames) -> np.ndarray:
        """(n,) angle (rad) between what is held and the TCP frames ``frames`` (n, 4, 4) or
        (n, 3, 3): the angle between the tool's z axis and ``axis``, or the angle of the
        rotation from ``rotation`` to the frame."""
        f = np.asarray(frames, dtype=float)
        r = f[..., :3, :3]
        if self.axis is not None:
            z = r[..., :, 2]
            a = np.asarray(self.axis)
            # atan2 of |z × a| and z · a: accurate at small angles, where acos is not.
            return np.arctan2(np.linalg.norm(np.cross(z, a), axis=-1), z @ a)
        assert self.rotation is not None
        rel = np.einsum("ji,njk->nik", self.rotation, r.reshape(-1, 3, 3))
        skew = np.stack(
            [rel[:, 2, 1] - rel[:, 1, 2], rel[:, 0, 2] - rel[:, 2, 0], rel[:, 1, 0] - rel[:, 0, 1]],
            axis=-1,
        )
        trace = np.trace(rel, axis1=1, axis2=2)
        return np.arctan2(0.5 * np.linalg.norm(skew, axis=-1), 0.5 * (trace - 1.0)).reshape(
            r.shape[:-2]
        )

    def describe(self) -> str:
        """What is held, in words: "the tool axis held along (1, 0, 0) within 2°"."""
        deg = f"{math.degrees(self.tolerance_rad):.3g}°"
        if self.axis is not None:
            axis = ", ".join(f"{v:.6g}" for v in self.axis)
            return f"the tool axis held along ({axis}) within {deg}"
        return f"the tool rotation held within {deg}"

    def to_dict(self) -> dict:
        d: dict = {"tolerance_rad": self.tolerance_rad}
        if self.axis is not None:
            d["axis"] = list(self.axis)
        else:
            assert self.rotation is not None
            d["rotation"] = self.rotation.tolist()
        return d

    @classmethod
    def from_dict(cls, d: Mapping, prefix: str = "orientation.") -> ToolOrientation:
        """The inverse of :meth:`to_dict`, checked like the constructor (``prefix`` names the
        field in errors)."""
        if not isinstance(d, Mapping):
            raise OpahError(f"{prefix.rstrip('.')}: expected a table, got {type(d).__name__}")
        if "tolerance" in d:
            raise OpahError(ambiguous_tolerance(prefix))
        unknown = set(d) - {"axis", "rotation", "tolerance_rad"}
        if unknown:
            raise OpahError(f"{prefix.rstrip('.')}: unknown field(s) {sorted(unknown)}")
        return cls(
            d.get("axis"),
            d.get("rotation"),
            d.get("tolerance_rad", DEFAULT_ORIENTATION_TOLERANCE),
            prefix=prefix,
        )

    @classmethod
    def coerce(cls, value, prefix: str = "orientation.") -> ToolOrientation | None:
        """None, a :class:`ToolOrientation` or its dict → ToolOrientation or None."""
        if value is None or isinstance(value, ToolOrientation):
            return value
        return cls.from_dict(value, prefix)

    def __eq__(self, other) -> bool:
        if not isinstance(other, ToolOrientation):
            return NotImplemented
        return self.to_dict() == other.to_dict()

    def __hash__(self) -> int:
        return hash(repr(self))

    def __repr__(self) -> str:
        held = f"axis={self.axis}" if self.axis is not None else f"rotation={self._rounded()}"
        return f"ToolOrientation({held}, tolerance_rad={self.tolerance_rad:.6g})"

    def _rounded(self) -> list:
        assert self.rotation is not None
        return np.round(self.rotation, 6).tolist()
