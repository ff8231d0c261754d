"""opah: optimal end-effector paths from cubic Bézier curves with three shape parameters.

The OPA-H method of Bulut (Robotica, 2022) on a Rust core. Start with :func:`plan` (or the
``opah plan`` command), :class:`Curve` and :func:`batch_metrics`; every array is
C-contiguous float64 and points are (n, 3).
"""

import logging

from . import examples, obstacles, robot
from ._core import CancelToken, __version__
from .clearance import ClearanceResult, batch_clearance, check_obstacles, clearance
from .curve import METRICS, Curve, basis, batch_metrics
from .developable import DevelopablePartner, best_developable_partner, developable_partner
from .engine import SweepResult, sweep
from .errors import (
    ArrayShapeError,
    DegenerateError,
    DomainError,
    NonFiniteError,
    OpahError,
    ScenarioError,
    UnreachableError,
)
from .planning import Pair, PlanResult, plan
from .scenario import Scenario
from .shape import NONNEGATIVE_BOX, PAPER_BOX, ShapeBox, sample_shapes
from .surface import RuledSurface, surface_summary

# The library logs (stage timings and counts at INFO, choices at DEBUG) through loggers named
# after its modules and configures no output: the application does (`opah -v` for the CLI).
logging.getLogger(__name__).addHandler(logging.NullHandler())

__all__ = [
    "METRICS",
    "NONNEGATIVE_BOX",
    "PAPER_BOX",
    "ArrayShapeError",
    "CancelToken",
    "ClearanceResult",
    "Curve",
    "DegenerateError",
    "DevelopablePartner",
    "DomainError",
    "NonFiniteError",
    "OpahError",
    "Pair",
    "PlanResult",
    "RuledSurface",
    "Scenario",
    "ScenarioError",
    "ShapeBox",
    "SweepResult",
    "UnreachableError",
    "__version__",
    "basis",
    "batch_clearance",
    "batch_metrics",
    "best_developable_partner",
    "check_obstacles",
    "clearance",
    "developable_partner",
    "examples",
    "obstacles",
    "plan",
    "robot",
    "sample_shapes",
    "surface_summary",
    "sweep",
]
