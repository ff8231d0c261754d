"""Shared fixtures: the paper's examples and tables as shipped inside the package, and a
two-segment route scenario in front of the Gen3."""

from __future__ import annotations

import pytest
from hypothesis import settings

from opah.paper.datafiles import load

settings.register_profile("ci", max_examples=60, deadline=None, derandomize=True)
settings.load_profile("ci")


def _data(name: str):
    return load(name)


@pytest.fixture(scope="session")
def paper_examples():
    return _data("paper_examples.json")["examples"]


@pytest.fixture(scope="session")
def paper_tables():
    return _data("paper_tables.json")["tables"]


@pytest.fixture(scope="session")
def two_legs():
    """A route scenario of two segments through a via point, in front of the Gen3 (base
    frame, m), one box below the path."""
    return {
        "name": "two legs",
        "units": "m",
        "start": [0.45, 0.2, 0.3],
        "via": [[0.5, 0.0, 0.36]],
        "goal": [0.45, -0.2, 0.3],
        "margin": 0.05,
        "obstacles": [
            {"type": "box", "center": [0.45, 0.0, 0.12], "half_extents": [0.1, 0.1, 0.02]}
        ],
    }
