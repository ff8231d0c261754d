"""``--tool-axis X,Y,Z|none`` and ``--tool-axis-tolerance DEG``: the tool's orientation held
along the motion (:class:`opah.robot.ToolOrientation`), for ``opah plan`` and ``opah motion``;
given, they override the scenario's ``tool_orientation`` (``none``: hold none)."""

from __future__ import annotations

import argparse
import math

import numpy as np

from .common import UsageError

#: ``--tool-axis none``: hold no orientation, whatever the scenario or the plan held.
NO_AXIS = "none"


def unit_axis(text: str) -> np.ndarray | str:
    """An argparse type: 3 comma-separated numbers, a unit vector (within 1e-6), or
    :data:`NO_AXIS`."""
    if text == NO_AXIS:
        return NO_AXIS
    try:
        vals = np.array([float(v) for v in text.split(",")])
    except ValueError:
        vals = np.array([])
    if vals.shape != (3,) or not np.isfinite(vals).all():
        raise argparse.ArgumentTypeError(f"expected 3 comma-separated numbers, got {text!r}")
    norm = float(np.linalg.norm(vals))
    if abs(norm - 1.0) > 1e-6:
        raise argparse.ArgumentTypeError(
            f"expected a unit vector, got {text!r} (length {norm:.6g})"
        )
    return vals


unit_axis.__name__ = "unit vector"


def degrees(text: str) -> float:
    """An argparse type: an angle in degrees, 0 < θ ≤ 90 → rad."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected degrees, got {text!r}") from None
    if not (math.isfinite(v) and 0.0 < v <= 90.0):
        raise argparse.ArgumentTypeError(f"expected an angle in degrees in (0, 90], got {text!r}")
    return math.radians(v)


degrees.__name__ = "degrees"


def add_orientation_arguments(p, needs: str = "", overrides: str = "") -> None:
    """Adds ``--tool-axis`` and ``--tool-axis-tolerance`` to the parser ``p`` (``needs``
    starts their help, e.g. "with --arm-clearance: "; ``overrides`` ends it: what the option
    overrides)."""
    p.add_argument(
        "--tool-axis",
        type=unit_axis,
        metavar="X,Y,Z|none",
        help=f"{needs}hold the tool's z axis (for the Robotiq 2F-85, flange to fingertips) "
        "along this unit vector of the robot's base frame over the whole motion, the roll "
        "about it free (e.g. 1,0,0: pointing into a shelf in front of the arm; write "
        "--tool-axis=-1,0,0 when the first number is negative); none: hold no orientation"
        + (f"; overrides {overrides}" if overrides else ""),
    )
    p.add_argument(
        "--tool-axis-tolerance",
        type=degrees,
        metavar="DEG",
        help="with --tool-axis: the largest angle (degrees, > 0 and ≤ 90) the timed motion may "
        "turn the axis away (default 2)",
    )


def orientation_from(args) -> tuple[bool, object]:
    """(given, held): whether the arguments override the orientation, and the
    :class:`opah.robot.ToolOrientation` they ask for (None for ``--tool-axis none``)."""
    if args.tool_axis_tolerance is not None and (
        args.tool_axis is None or isinstance(args.tool_axis, str)
    ):
        raise UsageError("argument --tool-axis-tolerance: needs --tool-axis X,Y,Z")
    if args.tool_axis is None:
        return False, None
    if isinstance(args.tool_axis, str):  # NO_AXIS
        return True, None
    from ..robot import ToolOrientation

    tol = args.tool_axis_tolerance
    return True, ToolOrientation(axis=args.tool_axis, **({} if tol is None else {"tolerance": tol}))
