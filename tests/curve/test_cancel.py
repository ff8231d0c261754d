"""The cancellation token of the batch calls: cancelled before, or from another thread while
the (GIL-released) batch runs, the call raises opah.errors.Cancelled and returns nothing."""

from __future__ import annotations

import threading

import numpy as np
import pytest

import opah
from opah.errors import Cancelled, OpahError
from opah.scene import Scene, Sphere

CP = np.array([[0.0, 0.0, 0.0], [1.0, 2.0, 0.0], [3.0, 2.0, 1.0], [4.0, 0.0, 0.0]])
SCENE = Scene([Sphere([2.0, 3.0, 0.5], 0.5)])


def shapes(n: int) -> np.ndarray:
    return np.random.default_rng(11).uniform(0.0, 1.0, size=(n, 3))


def test_token_state():
    tok = opah.CancelToken()
    assert tok.is_cancelled is False
    tok.cancel()
    tok.cancel()  # idempotent
    assert tok.is_cancelled is True
    assert "cancelled=True" in repr(tok)


def test_cancelled_is_not_an_input_error():
    assert issubclass(Cancelled, Exception)
    assert not issubclass(Cancelled, (OpahError, ValueError))


def test_uncancelled_token_changes_nothing():
    sh = shapes(1000)
    tok = opah.CancelToken()
    a = opah.batch_metrics(CP, sh, scene=SCENE, margin=0.2, cancel=tok)
    b = opah.batch_metrics(CP, sh, scene=SCENE, margin=0.2)
    for k in b:
        np.testing.assert_array_equal(a[k], b[k])
    np.testing.assert_array_equal(
        opah.batch_clearance(CP, sh, SCENE, cancel=tok), opah.batch_clearance(CP, sh, SCENE)
    )


@pytest.mark.parametrize(
    "call",
    [
        lambda sh, tok: opah.batch_metrics(CP, sh, cancel=tok),
        lambda sh, tok: opah.batch_metrics(CP, sh, scene=SCENE, margin=0.2, cancel=tok),
        lambda sh, tok: opah.batch_clearance(CP, sh, SCENE, cancel=tok),
        lambda sh, tok: opah.batch_clearance(CP, sh, SCENE, margin=0.2, cancel=tok),
    ],
    ids=["metrics", "metrics+clearance", "clearance", "clearance-margin"],
)
def test_cancelled_before(call):
    tok = opah.CancelToken()
    tok.cancel()
    with pytest.raises(Cancelled, match="cancelled"):
        call(shapes(2000), tok)


@pytest.mark.parametrize("which", ["metrics", "clearance"])
def test_cancelled_while_running(which):
    # About a second of work at full speed; another thread cancels after 10 ms.
    sh = shapes(4_000_000 if which == "metrics" else 2_000_000)
    tok = opah.CancelToken()
    timer = threading.Timer(0.01, tok.cancel)
    timer.start()
    try:
        with pytest.raises(Cancelled):
            if which == "metrics":
                opah.batch_metrics(CP, sh, cancel=tok)
            else:
                opah.batch_clearance(CP, sh, SCENE, cancel=tok)
    finally:
        timer.cancel()
    assert tok.is_cancelled
