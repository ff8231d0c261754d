"""opah: optimal end-effector paths from cubic Bézier curves with three shape parameters.

The OPA-H method of Bulut (Robotica, 2022) on a Rust core. Start with :class:`Curve` and
:func:`batch_metrics`; every array is C-contiguous float64, points are (n, 3).
"""

from . import obstacles
from ._core import __version__
from .clearance import ClearanceResult, batch_clearance, check_obstacles, clearance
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
from .surface import (
    DevelopablePartner,
    RuledSurface,
    best_developable_partner,
    developable_partner,
    surface_summary,
)

__all__ = [
    "METRICS",
    "NONNEGATIVE_BOX",
    "PAPER_BOX",
    "ArrayShapeError",
    "ClearanceResult",
    "Curve",
    "DegenerateError",
    "DevelopablePartner",
    "DomainError",
    "NonFiniteError",
    "OpahError",
    "RuledSurface",
    "ScenarioError",
    "ShapeBox",
    "UnreachableError",
    "__version__",
    "basis",
    "batch_clearance",
    "batch_metrics",
    "best_developable_partner",
    "developable_partner",
    "check_obstacles",
    "clearance",
    "obstacles",
    "sample_shapes",
    "surface_summary",
]
