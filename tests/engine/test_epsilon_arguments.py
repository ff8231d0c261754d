"""The ε-dominance archive's arguments: ε relative to the pilot's range (one value or four)
and absolute box widths (four), each refused with a one-line OpahError naming it; the
accepted values as float64 arrays."""

from __future__ import annotations

import numpy as np
import pytest

from opah.engine import EpsilonFront
from opah.errors import OpahError


@pytest.mark.parametrize("bad", [1e-3 + 1j, [1e-3, 1e-3, 1e-3, 1e-3 + 0j], True, [True] * 4])
def test_complex_and_boolean_values_are_refused(bad):
    with pytest.raises(OpahError) as err:
        EpsilonFront(relative=bad)
    assert str(err.value) == f"epsilon: expected one or four numbers > 0, got {bad!r}"
    with pytest.raises(OpahError) as err:
        EpsilonFront(widths=bad)
    assert str(err.value) == (f"widths: expected four numbers > 0 (one per objective), got {bad!r}")


def test_widths_are_four_values_and_epsilon_may_be_one():
    with pytest.raises(OpahError) as err:
        EpsilonFront(widths=0.1)
    assert str(err.value) == "widths: expected four numbers > 0 (one per objective), got 0.1"
    e = EpsilonFront(relative=2)
    assert e.relative.dtype == np.float64 and e.relative.tolist() == [2.0] * 4
    e = EpsilonFront(relative=[1, 2, 3, 4], widths=[1, 2, 3, 4])
    assert e.widths.dtype == np.float64 and e.widths.tolist() == [1.0, 2.0, 3.0, 4.0]
    assert e.relative.tolist() == [1.0, 2.0, 3.0, 4.0]


def test_the_boxes_are_counted_from_the_pilots_minimum():
    # Box k of objective j is [lo_j + k ε_j, lo_j + (k + 1) ε_j): another origin would give
    # another (equally valid) archive, not the documented one.
    rng = np.random.default_rng(3)
    lo, widths = np.array([5.0, -2.0, 0.25, 1e3]), np.array([0.5, 0.1, 0.02, 7.0])
    obj = lo + rng.uniform(0, 50, (200, 4)) * widths
    e = EpsilonFront(widths=widths, lo=lo)
    want = np.floor((obj - lo[None]) / widths[None])
    np.testing.assert_array_equal(e.boxes(obj), want)
    np.testing.assert_array_equal(e.boxes(lo[None] + 3 * widths[None]), [[3.0, 3.0, 3.0, 3.0]])
