"""The sweep engine under :func:`opah.sweep` and :func:`opah.plan`.

Modules: :mod:`~opah.engine.stream` (the λ draws, block by block), :mod:`~opah.engine.block`
(one block's margin check and metrics), :mod:`~opah.engine.reducers` (what blocks reduce
to), :mod:`~opah.engine.executors` (where they run), :mod:`~opah.engine.sweep` (the loop).
"""

from .reducers import (
    BestPairs,
    Counts,
    EpsilonFront,
    Front,
    MetricStats,
    MetricSummary,
    PairTable,
    ParetoFront,
    Reducer,
    ValidCounts,
)
from .result import SweepResult
from .stream import BLOCK_SIZE, Stream
from .sweep import sweep

__all__ = [
    "BLOCK_SIZE",
    "BestPairs",
    "Counts",
    "EpsilonFront",
    "Front",
    "MetricStats",
    "MetricSummary",
    "PairTable",
    "ParetoFront",
    "Reducer",
    "Stream",
    "SweepResult",
    "ValidCounts",
    "sweep",
]
