"""Shared fixtures: the paper's examples and tables as shipped inside the package."""

from __future__ import annotations

import signal

import numpy as np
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


def polygon(examples, example: int, row: int) -> np.ndarray:
    """(4, 3) control points of curve r_row (and r_{row+10}) of a paper example."""
    e = examples[str(example)]
    a, b = e["rows"][row - 1]
    return np.array([e["start"], a, b, e["goal"]], dtype=float)


def row_of(curve_name: str) -> int:
    """'r_14' -> 4: r_k and r_{k+10} share obstacle row k."""
    return (int(curve_name.split("_")[1]) - 1) % 10 + 1


def default_sigint() -> None:
    """``preexec_fn`` for a child that a test sends SIGINT: Ctrl-C at a terminal always has the
    default disposition, but a suite started in the background (``nohup``, ``&``) inherits SIGINT
    ignored, and Python then installs no KeyboardInterrupt handler in the child."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
