"""The exceptions opah raises for bad input. All subclass :class:`OpahError`, a ValueError."""

from ._core import (
    ArrayShapeError,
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
    "DegenerateError",
    "DomainError",
    "NonFiniteError",
    "OpahError",
    "OpahWarning",
    "ScenarioError",
    "UnreachableError",
]
