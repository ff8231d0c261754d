"""Every error of the core says where the bad input is: ``exc.arg`` and ``exc.loc``."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import opah
from opah import _core

P = [[0, 0, 0], [1, 1, 0], [2, 1, 0], [3, 0, 0]]


@pytest.mark.parametrize(
    ("call", "kind", "arg", "loc"),
    [
        (lambda: opah.Curve([[0, 0, 0], [1, 1, 0], [2, 1, 0], [0, 0, 0]]), opah.DegenerateError,
         "control_points", ("control_points",)),
        (lambda: opah.batch_metrics(P, [[0, 0, 0], [0.1, np.nan, 0]]), opah.NonFiniteError,
         "shapes", ("shapes", 1, 1)),
        (lambda: opah.batch_metrics(P, [[0, 0, 0], [0, 0, 0], [0.1, 0, 5]]), opah.DomainError,
         "shapes", ("shapes", 2, 2)),
        (lambda: _core.SceneCore(
            [opah.scene.Point([0, 0, 0])._spec(), {"type": "sphere", "center": np.zeros(3), "radius": -1.0}]
        ), opah.OpahError, "obstacles[1].radius", ("obstacles", 1, "radius")),
    ],
)  # fmt: skip
def test_a_core_error_carries_its_location(call, kind, arg, loc):
    with pytest.raises(kind) as info:
        call()
    e = info.value
    assert type(e) is kind and e.arg == arg and e.loc == loc
    assert str(e).startswith(arg)  # the message says the same place


def test_errors_raised_in_python_have_the_defaults():
    e = opah.OpahError("keep: must be an integer")
    assert e.arg is None and e.loc == ()
    assert opah.ScenarioError("x").loc == ()


def test_unreachable_error_declares_index_reason_and_t():
    e = opah.UnreachableError(
        "points[3] is unreachable: out of reach", index=3, reason="out of reach"
    )
    assert (e.index, e.reason, e.t) == (3, "out of reach", None)
    back = pickle.loads(pickle.dumps(e))
    assert type(back) is opah.UnreachableError and str(back) == str(e)
    assert (back.index, back.reason, back.t) == (3, "out of reach", None)
    assert opah.UnreachableError("no index").index is None
