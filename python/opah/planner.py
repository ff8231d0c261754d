"""Deprecated alias of :mod:`opah.planning`: ``from opah.planning import plan, PlanResult``.

Kept so that ``from opah.planner import plan, PlanResult, Pair, ...`` go on working: the
module imported is :mod:`opah.planning` itself. Nothing inside the package imports this one.
"""

import sys
import warnings

from . import planning as _target

warnings.warn(
    "opah.planner is deprecated: import from opah.planning", DeprecationWarning, stacklevel=2
)
# The import system hands on what sys.modules holds once this file has run: the real module.
sys.modules[__name__] = _target
