"""opah: optimal end-effector paths from cubic Bézier curves with three shape parameters.

The OPA-H method of Bulut (Robotica, 2022) on a Rust core. Start with :class:`Curve` and
:func:`batch_metrics`; every array is C-contiguous float64, points are (n, 3).
"""

from . import robot
from ._core import __version__
from .curve import METRICS, Curve, basis, batch_metrics
from .errors import (
    ArrayShapeError,
    DegenerateError,
    DomainError,
    NonFiniteError,
    OpahError,
    ScenarioError,
    UnreachableError,
)
from .shape import NONNEGATIVE_BOX, PAPER_BOX, ShapeBox, sample_shapes

__all__ = [
    "METRICS",
    "NONNEGATIVE_BOX",
    "PAPER_BOX",
    "ArrayShapeError",
    "Curve",
    "DegenerateError",
    "DomainError",
    "NonFiniteError",
    "OpahError",
    "ScenarioError",
    "ShapeBox",
    "UnreachableError",
    "__version__",
    "basis",
    "batch_metrics",
    "robot",
    "sample_shapes",
]
