"""The exceptions opah raises. Bad input: subclasses of :class:`OpahError`, a ValueError.
:class:`Cancelled` (a computation stopped through its :class:`opah.CancelToken`) is not about
input, so it is a plain Exception, not an OpahError."""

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
    """A pose the robot cannot reach; the message names the index of the first one and why."""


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
