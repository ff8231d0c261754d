"""The paper's control polygons by row, for tests in any package (a conftest is not importable
by name once a second conftest.py exists below tests/)."""

from __future__ import annotations

import numpy as np


def polygon(examples, example: int, row: int) -> np.ndarray:
    """(4, 3) control points of curve r_row (and r_{row+10}) of a paper example."""
    e = examples[str(example)]
    a, b = e["rows"][row - 1]
    return np.array([e["start"], a, b, e["goal"]], dtype=float)


def row_of(curve_name: str) -> int:
    """'r_14' -> 4: r_k and r_{k+10} share obstacle row k."""
    return (int(curve_name.split("_")[1]) - 1) % 10 + 1
