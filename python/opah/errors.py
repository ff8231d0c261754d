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


class UnreachableError(OpahError):
    """A pose the robot cannot reach; the message names the index of the first one and why."""


__all__ = [
    "ArrayShapeError",
    "Cancelled",
    "DegenerateError",
    "DomainError",
    "NonFiniteError",
    "OpahError",
    "OpahWarning",
    "ScenarioError",
    "UnreachableError",
]
