"""The metric names are written once, in the binding: the Python tuples are the core's, and
every batch returns exactly those columns, in that order."""

from __future__ import annotations

import numpy as np

import opah
from opah import _core
from opah.curve.smoothness import SMOOTHNESS, batch_smoothness
from opah.engine.reducers.front import OBJECTIVES
from opah.objectives import PAPER_TERMS

CP = np.array([[0.0, 0, 0], [1, 2, 0], [3, 2, 1], [4, 0, 0]])
SHAPES = np.zeros((2, 3))


def test_the_python_names_are_the_cores():
    assert opah.METRICS == _core.METRIC_NAMES
    assert SMOOTHNESS == _core.SMOOTHNESS_NAMES == ("arc_jerk", "max_curvature")
    assert tuple(opah.batch_metrics(CP, SHAPES)) == opah.METRICS
    assert tuple(opah.Curve(CP).metrics()) == opah.METRICS
    assert tuple(batch_smoothness(CP, SHAPES)) == SMOOTHNESS


def test_the_objectives_name_metric_columns_that_exist():
    assert OBJECTIVES == tuple(t.metric for t in PAPER_TERMS)
    assert OBJECTIVES == ("jerk_energy", "curvature_energy", "distance_objective", "length")
    assert set(OBJECTIVES) <= set(opah.METRICS)
