"""The paper's three worked examples (Eqs. 9–11), shipped with the package.

Each example has a start, a goal and 10 rows of two obstacles; row k gives the inner
control points of curve r_k (and r_{k+10}), so the scenario lists the 20 points in row order
with ``candidates = "rows"``. The paper's clearance margin is 0.5 (Algorithm 3); it states
no weights α (the default (1/4, 1/4, 1/4, 1/4) is used) and no number of samples.
"""

from __future__ import annotations

import re

import numpy as np

from ..errors import OpahError
from ..scenario import Scenario
from ..scene.kinds import Point
from ..scenes import SCENES, scene
from .datafiles import examples, tables

# The scenes beyond the paper are listed beside the paper's examples (opah.examples.SCENES).
__all__ = ["SCENES", "curve_number", "paper", "polygon", "scene", "tables"]


def paper(example: int = 1, **changes) -> Scenario:
    """The scenario of the paper's Example 1, 2 or 3 (``changes`` override fields)."""
    ex = examples()["examples"].get(str(example))
    if ex is None:
        raise OpahError(f"example: the paper has examples 1, 2 and 3, not {example!r}")
    obstacles = [Point(p) for row in ex["rows"] for p in row]
    fields = {
        "start": ex["start"],
        "goal": ex["goal"],
        "obstacles": obstacles,
        "candidates": "rows",
        "margin": examples()["clearance_margin"],
        "name": f"paper example {example}",
    }
    fields.update(changes)
    return Scenario(**fields)


def polygon(example: int, curve: str) -> np.ndarray:
    """(4, 3) control points of curve r_k (k = 1..20) of a paper example: (start, row k, goal).

    r_k and r_{k+10} share the polygon of obstacle row k (1-based, modulo 10).
    """
    ex = examples()["examples"].get(str(example))
    if ex is None:
        raise OpahError(f"example: the paper has examples 1, 2 and 3, not {example!r}")
    row = (curve_number(curve) - 1) % 10
    a, b = ex["rows"][row]
    return np.array([ex["start"], a, b, ex["goal"]], dtype=float)


def curve_number(name: str) -> int:
    """k of the paper's curve name "r_k" (k ≥ 1)."""
    m = re.fullmatch(r"r_(\d+)", str(name).strip())
    if m is None or int(m.group(1)) < 1:
        raise OpahError(f"curve: expected a paper curve name r_k (k ≥ 1), got {name!r}")
    return int(m.group(1))
