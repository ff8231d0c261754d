"""The paper's numbers as shipped in ``opah/paper/data/`` (read once, cached).

- ``paper_examples.json``: the start, goal and 10 rows of two obstacle points of each of the
  paper's Examples 1–3 (Eqs. 9–11) and its clearance margin;
- ``paper_tables.json``: Tables I–VI as printed (λ to 4 decimals, lengths, OP values);
- ``paper_placements.json``: where each example sits in front of a Kinova Gen3.
"""

from __future__ import annotations

import json
from functools import cache
from importlib import resources

__all__ = ["examples", "load", "tables"]


@cache
def load(name: str) -> dict:
    """The parsed JSON file ``name`` of ``opah/paper/data/`` (e.g. "paper_examples.json")."""
    return json.loads(
        resources.files("opah.paper").joinpath("data").joinpath(name).read_text(encoding="utf-8")
    )


def examples() -> dict:
    """``{"clearance_margin": 0.5, "examples": {"1": {"start", "goal", "rows"}, ...}}``."""
    return load("paper_examples.json")


def tables() -> dict:
    """The paper's Tables I–VI by their numeral ("I" .. "VI")."""
    return load("paper_tables.json")["tables"]
