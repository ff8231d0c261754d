"""The arm cell's options, one definition for ``opah plan``, ``opah motion`` and ``opah
report``: ``--tool NAME|none`` (the tool on the Gen3's flange, whose TCP follows the path),
``--tool-axis X,Y,Z|none`` and ``--tool-axis-tolerance-deg DEG`` (the orientation the TCP
holds, :class:`opah.robot.ToolOrientation`). Given, they override what the scenario file (for
``plan``) or the plan (for ``motion`` and ``report``) says; ``none`` means no tool / no held
orientation.

Angles: the option takes degrees and says so in its name; files and the library store
radians (``tolerance_rad``). The old ``--tool-axis-tolerance``, whose unit was ambiguous, is
refused with a pointer to the new name.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from ..robot.tool import TOOLS
from .common import UsageError

#: ``--tool none`` / ``--tool-axis none``: no tool, no held orientation, whatever the
#: scenario or the plan says.
NONE = "none"
NO_AXIS = NONE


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


def _renamed(text: str) -> float:
    raise argparse.ArgumentTypeError(
        "the unit is ambiguous: write --tool-axis-tolerance-deg DEG (degrees)"
    )


def add_tool_arguments(p, needs: str = "", overrides: str = "the plan's") -> None:
    """Adds ``--tool``, ``--tool-axis`` and ``--tool-axis-tolerance-deg`` to the parser ``p``
    (``needs`` starts their help, e.g. "with --arm-clearance: "; ``overrides`` names what they
    override: "the plan's" or "the scenario file's")."""
    p.add_argument(
        "--tool",
        choices=(NONE, *TOOLS),
        help=f"{needs}the tool on the Gen3's flange: its TCP follows the path and its capsules "
        f"are checked with the links; overrides {overrides} tool (none: the bare flange)",
    )
    p.add_argument(
        "--tool-axis",
        type=unit_axis,
        metavar="X,Y,Z|none",
        help=f"{needs}hold the tool's z axis (for the Robotiq 2F-85, flange to fingertips) "
        "along this unit vector of the robot's base frame over the whole motion, the roll "
        "about it free (e.g. 1,0,0: pointing into a shelf in front of the arm; write "
        "--tool-axis=-1,0,0 when the first number is negative); none: hold no orientation; "
        f"overrides {overrides} tool_orientation",
    )
    p.add_argument(
        "--tool-axis-tolerance-deg",
        type=degrees,
        metavar="DEG",
        help="with --tool-axis: the largest angle in degrees (> 0 and ≤ 90) the timed motion "
        "may turn the axis away (default 2; files store it in radians, tolerance_rad)",
    )
    # Defined, so that argparse does not take it for an abbreviation of the new name.
    p.add_argument("--tool-axis-tolerance", type=_renamed, help=argparse.SUPPRESS)


def tool_from(args):
    """The :class:`opah.robot.Robot` the ``--tool`` option asks for (a Gen3 with that tool,
    or the bare flange for ``none``), or None when it is not given."""
    if args.tool is None:
        return None
    from ..robot import gen3

    return gen3(tool=None if args.tool == NONE else args.tool)


def orientation_from(args) -> tuple[bool, object]:
    """(given, held): whether the arguments override the orientation, and the
    :class:`opah.robot.ToolOrientation` they ask for (None for ``--tool-axis none``)."""
    if args.tool_axis_tolerance_deg is not None and (
        args.tool_axis is None or isinstance(args.tool_axis, str)
    ):
        raise UsageError("argument --tool-axis-tolerance-deg: needs --tool-axis X,Y,Z")
    if args.tool_axis is None:
        return False, None
    if isinstance(args.tool_axis, str):  # NO_AXIS
        return True, None
    from ..robot import ToolOrientation

    tol = args.tool_axis_tolerance_deg
    return True, ToolOrientation(
        axis=args.tool_axis, **({} if tol is None else {"tolerance_rad": tol})
    )
