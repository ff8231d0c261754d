"""The paper's three worked examples (Eqs. 9–11), shipped with the package.

Each example has a start, a goal and 10 rows of two obstacles; row k gives the inner
control points of curve r_k (and r_{k+10}), so the scenario lists the 20 points in row order
with ``candidates = "rows"``. The paper's clearance margin is 0.5 (Algorithm 3); it states
no weights α (the default (1/4, 1/4, 1/4, 1/4) is used) and no number of samples.
"""

from __future__ import annotations

import json
from functools import cache
from importlib import resources

from .errors import OpahError
from .obstacles import Point
from .scenario import Scenario


@cache
def _data() -> dict:
    return json.loads(resources.files("opah").joinpath("data", "paper_examples.json").read_text())


@cache
def tables() -> dict:
    """The paper's Tables I–VI as transcribed into ``data/paper_tables.json``."""
    return json.loads(resources.files("opah").joinpath("data", "paper_tables.json").read_text())[
        "tables"
    ]


def paper(example: int = 1, **changes) -> Scenario:
    """The scenario of the paper's Example 1, 2 or 3 (``changes`` override fields)."""
    ex = _data()["examples"].get(str(example))
    if ex is None:
        raise OpahError(f"example: the paper has examples 1, 2 and 3, not {example!r}")
    obstacles = [Point(p) for row in ex["rows"] for p in row]
    fields = {
        "start": ex["start"],
        "goal": ex["goal"],
        "obstacles": obstacles,
        "candidates": "rows",
        "margin": _data()["clearance_margin"],
        "name": f"paper example {example}",
    }
    fields.update(changes)
    return Scenario(**fields)
