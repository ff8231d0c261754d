"""The exceptions opah raises. Bad input: subclasses of :class:`OpahError`, a ValueError.
:class:`Cancelled` (a computation stopped through its :class:`opah.CancelToken`) is not about
input, so it is a plain Exception, not an OpahError.

An error of the core says where the bad input is, as pydantic-core's errors do: ``exc.arg``
is the argument's path (``"obstacles[1].radius"``) and ``exc.loc`` the same as a tuple of
names and 0-based indices (``("obstacles", 1, "radius")``; ``("shapes", 1, 1)`` for λ2 of row
1). Errors raised in Python leave them at their defaults, ``None`` and ``()``."""

import os
import sys
import types
import warnings

from ._core import (
    ArrayShapeError,
    Cancelled,
    DegenerateError,
    DomainError,
    NonFiniteError,
    OpahError,
)


class ScenarioError(OpahError):
    """A scenario file or object is invalid; the message names the file and the field."""


class OpahWarning(UserWarning):
    """Input opah accepted but had to interpret or repair (the message says exactly how)."""


class MissingFileError(OpahError, FileNotFoundError):
    """An input file (a mesh, a point cloud) that does not exist; the message names it and,
    read from a scenario, the scenario file and the obstacle. Also a FileNotFoundError."""


class UnreachableError(OpahError):
    """A pose the robot cannot reach; the message names the index of the first one and why.

    Attributes:
        index: the index of the first unreachable pose (or path point), None if unknown.
        reason: why it is unreachable ("no IK solution converged", "joint jump", ...).
        t: the curve parameter of that point, when the pose was a point of a curve.
    """

    index: int | None
    reason: str | None
    t: float | None

    def __init__(
        self,
        message: str,
        *,
        index: int | None = None,
        reason: str | None = None,
        t: float | None = None,
    ):
        super().__init__(message)
        self.index, self.reason, self.t = index, reason, t

    def __reduce__(self):
        # Pickled (process and Dask workers) with its attributes, not the message alone.
        return (type(self), self.args, self.__dict__)


__all__ = [
    "ArrayShapeError",
    "Cancelled",
    "DegenerateError",
    "DomainError",
    "MissingFileError",
    "NonFiniteError",
    "OpahError",
    "OpahWarning",
    "ScenarioError",
    "UnreachableError",
]


_PACKAGE = os.path.dirname(os.path.abspath(__file__)) + os.sep


def _inside(frame: types.FrameType) -> bool:
    return os.path.abspath(frame.f_code.co_filename).startswith(_PACKAGE)


def warn_caller(message: str) -> None:
    """Issues an :class:`OpahWarning` attributed to the first frame outside the opah package:
    the caller's own line, however deep inside opah the input was read (a direct ``Mesh(...)``,
    ``Obstacle.from_dict``, a scenario file), which no fixed ``stacklevel`` gets right. Code
    generated at run time (a dataclass's ``__init__``, file ``<string>``) that opah called
    counts as opah's."""
    frame: types.FrameType | None = sys._getframe(0)
    level = 1
    while frame is not None and (
        _inside(frame)
        or (frame.f_code.co_filename.startswith("<") and frame.f_back and _inside(frame.f_back))
    ):
        frame, level = frame.f_back, level + 1
    warnings.warn(message, OpahWarning, stacklevel=level)
