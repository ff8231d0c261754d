"""opah: optimal end-effector paths from cubic Bézier curves with three shape parameters.

The OPA-H method of Bulut (Robotica, 2022) on a Rust core. Start with :func:`plan` (or the
``opah plan`` command), :class:`Curve` and :func:`batch_metrics`; every array is
C-contiguous float64 and points are (n, 3).
"""

# The names below are imported on first use (PEP 562), so that `import opah` costs nothing
# until one is used: the command line catches Ctrl-C from its first line, and `opah --help`
# does not wait for numpy and scipy. `from opah import X` and `opah.X` work as before.

from __future__ import annotations

import importlib
import logging

# Where each public name is defined; __init__.pyi imports them the same way, for the type
# checkers (tests/package/test_lazy_import.py checks that the two agree).
_SOURCE = {
    "CancelToken": "_core",
    "__version__": "_core",
    "ClearanceResult": "scene.clearance",
    "batch_clearance": "scene.clearance",
    "check_obstacles": "scene.clearance",
    "clearance": "scene.clearance",
    "METRICS": "curve.bezier",
    "Curve": "curve.bezier",
    "basis": "curve.bezier",
    "batch_metrics": "evaluate",
    "DevelopablePartner": "curve.developable",
    "best_developable_partner": "curve.developable",
    "developable_partner": "curve.developable",
    "SweepResult": "engine",
    "sweep": "engine",
    "ArrayShapeError": "errors",
    "DegenerateError": "errors",
    "DomainError": "errors",
    "MissingFileError": "errors",
    "NonFiniteError": "errors",
    "OpahError": "errors",
    "ScenarioError": "errors",
    "UnreachableError": "errors",
    "Path": "curve.path",
    "Pair": "planning",
    "PlanResult": "planning",
    "plan": "planning",
    "Scenario": "scenario",
    "NONNEGATIVE_BOX": "curve.shape",
    "PAPER_BOX": "curve.shape",
    "ShapeBox": "curve.shape",
    "sample_shapes": "curve.shape",
    "RuledSurface": "curve.surface",
    "surface_summary": "curve.surface",
}
# The public submodules, and where each lives: the paper's examples under their short name,
# the obstacles under the name they had before the scene became a package.
_SUBMODULES = {"examples": "paper.examples", "obstacles": "scene", "robot": "robot"}

# The library logs (stage timings and counts at INFO, choices at DEBUG) through loggers named
# after its modules and configures no output: the application does (`opah -v` for the CLI).
logging.getLogger(__name__).addHandler(logging.NullHandler())

# In ruff's order (constants, classes, the rest), the order of the stub's __all__.
__all__ = sorted(
    [*_SOURCE, *_SUBMODULES],
    key=lambda n: (0 if n.isupper() else 1 if n[0].isupper() else 2, n),
)


def __getattr__(name: str):
    source = _SOURCE.get(name)
    if source is not None:
        value = getattr(importlib.import_module(f"{__name__}.{source}"), name)
    elif name in _SUBMODULES:
        value = importlib.import_module(f"{__name__}.{_SUBMODULES[name]}")
    elif not name.startswith("__"):
        # Any submodule (opah.planning, opah.curve, ...), as an eager import made them
        # attributes; a name that is neither raises AttributeError as usual.
        try:
            value = importlib.import_module(f"{__name__}.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"{__name__}.{name}":
                raise
            raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
