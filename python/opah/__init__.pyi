"""Types of the names opah imports on first use (see __init__.py)."""

from . import robot
from . import scene as obstacles
from ._core import CancelToken, __version__
from .curve.bezier import METRICS, Curve, basis
from .curve.developable import DevelopablePartner, best_developable_partner, developable_partner
from .curve.path import Path
from .curve.shape import NONNEGATIVE_BOX, PAPER_BOX, ShapeBox, sample_shapes
from .curve.surface import RuledSurface, surface_summary
from .engine import SweepResult, sweep
from .errors import (
    ArrayShapeError,
    DegenerateError,
    DomainError,
    MissingFileError,
    NonFiniteError,
    OpahError,
    ScenarioError,
    UnreachableError,
)
from .evaluate import batch_metrics
from .paper import examples
from .planning import Pair, PlanResult, plan
from .scenario import Scenario
from .scene.clearance import ClearanceResult, batch_clearance, check_obstacles, clearance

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
    "MissingFileError",
    "NonFiniteError",
    "OpahError",
    "Pair",
    "Path",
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
