"""Reducers: what each block of a sweep reduces to, and how the partials merge."""

from .base import Reducer
from .best import BestPairs, PairTable
from .counts import Counts, ValidCounts
from .epsilon import EpsilonFront
from .front import OBJECTIVES, Front, ParetoFront
from .summary import SUMMARY_METRICS, MetricStats, MetricSummary

__all__ = [
    "OBJECTIVES",
    "SUMMARY_METRICS",
    "BestPairs",
    "Counts",
    "EpsilonFront",
    "Front",
    "MetricStats",
    "MetricSummary",
    "PairTable",
    "ParetoFront",
    "Reducer",
    "ValidCounts",
]
