"""The OPA-H planner: :func:`plan` and :class:`PlanResult` (see :mod:`opah.planning`).

Kept so ``from opah.planner import plan, PlanResult, Pair`` goes on working.
"""

from __future__ import annotations

from .engine.bound import op_lower_bound as _op_lower_bound
from .planning import PAIR_COLUMNS, Candidates, Pair, PlanResult, Refinement, plan

__all__ = [
    "PAIR_COLUMNS",
    "Candidates",
    "Pair",
    "PlanResult",
    "Refinement",
    "_op_lower_bound",
    "plan",
]
