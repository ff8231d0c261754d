"""Types of the names opah imports on first use (see __init__.py)."""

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
