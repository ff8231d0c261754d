"""What the sweep tests share besides fixtures (see conftest.py): the block size, the
reducers and a scene of many polygons."""

from __future__ import annotations

import numpy as np

from opah.engine import BestPairs, MetricSummary, ParetoFront, ValidCounts
from opah.scenario import Scenario

#: The sweeps' block size: small, so that a small sweep has many blocks.
BLOCK = 256


def reducers(k: int = 25):
    """The counts, summary, Pareto front and best-K reducers."""
    return (ValidCounts(), MetricSummary(), ParetoFront(), BestPairs(k))


def many_polygons(points: int = 12, samples: int = 10) -> Scenario:
    """``points`` random points, every ordered pair of them a polygon (points·(points − 1)
    polygons), ``samples`` pairs each: the many-polygons case, with seed 1."""
    rng = np.random.default_rng(0)
    pts = rng.uniform([25, 5, 10], [40, 30, 30], (points, 3))
    return Scenario(
        start=[27.25, 9, 14],
        goal=[37.25, 29, 29],
        obstacles=pts,
        candidates="permutations",
        samples=samples,
        seed=1,
    )
