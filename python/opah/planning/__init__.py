"""The planner on the sweep engine: :func:`plan` and its :class:`PlanResult`.

Stages, one module each: :mod:`~.screen`, :mod:`~.rank`, :mod:`~.certify`,
:mod:`~.cluster` (on :mod:`~.clustering`), :mod:`~.choose`, :mod:`~.arm_stage`, and the
continuous refinement :mod:`~.refine`; the result's parts: :mod:`~.pair`, :mod:`~.candidates`,
:mod:`~.refinement`, :mod:`~.result`, :mod:`~.comparison` (the paper's Tables II/IV/VI)
and JSON in :mod:`~.codec`.
"""

from .candidates import PAIR_COLUMNS, Candidates
from .comparison import Comparison, ComparisonRow, comparison
from .pair import Pair
from .plan import plan
from .refinement import Refinement
from .result import PlanResult

__all__ = [
    "PAIR_COLUMNS",
    "Candidates",
    "Comparison",
    "ComparisonRow",
    "Pair",
    "PlanResult",
    "Refinement",
    "comparison",
    "plan",
]
