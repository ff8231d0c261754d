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
import sys
import types

# Where each public name is defined; __init__.pyi imports them the same way, for the type
# checkers (tests/test_lazy_import.py checks that the two agree).
_SOURCE = {
    "CancelToken": "_core",
    "__version__": "_core",
    "ClearanceResult": "clearance",
    "batch_clearance": "clearance",
    "check_obstacles": "clearance",
    "clearance": "clearance",
    "METRICS": "curve",
    "Curve": "curve",
    "basis": "curve",
    "batch_metrics": "curve",
    "DevelopablePartner": "developable",
    "best_developable_partner": "developable",
    "developable_partner": "developable",
    "SweepResult": "engine",
    "sweep": "engine",
    "ArrayShapeError": "errors",
    "DegenerateError": "errors",
    "DomainError": "errors",
    "NonFiniteError": "errors",
    "OpahError": "errors",
    "ScenarioError": "errors",
    "UnreachableError": "errors",
    "Pair": "planning",
    "PlanResult": "planning",
    "plan": "planning",
    "Scenario": "scenario",
    "NONNEGATIVE_BOX": "shape",
    "PAPER_BOX": "shape",
    "ShapeBox": "shape",
    "sample_shapes": "shape",
    "RuledSurface": "surface",
    "surface_summary": "surface",
}
_SUBMODULES = ("examples", "obstacles", "robot")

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
    elif not name.startswith("__"):
        # Any submodule (opah.examples, opah.planning, ...), as an eager import made them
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


class _Package(types.ModuleType):
    # Importing the submodule opah.clearance makes the import system set the attribute
    # `clearance` of the package to that module; the public opah.clearance is the function.
    def __setattr__(self, name, value):
        if name in _SOURCE and isinstance(value, types.ModuleType):
            return
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package
