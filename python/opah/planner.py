"""Deprecated alias of :mod:`opah.planning`: ``from opah.planning import plan, PlanResult``.

Kept so that ``from opah.planner import plan, PlanResult, Pair, ...`` go on working: every
name is the one of :mod:`opah.planning`. Nothing inside the package imports this one.
"""

import warnings

from .planning import *  # noqa: F403
from .planning import __all__  # noqa: F401

warnings.warn(
    "opah.planner is deprecated: import from opah.planning", DeprecationWarning, stacklevel=2
)
