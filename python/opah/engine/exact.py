"""Exact, order-independent sums of floats (Shewchuk's non-overlapping partials).

A sweep's mean must not depend on the order in which blocks finish. Each block's values are
summed with ``math.fsum`` (correctly rounded, so one float per block that depends on the
block only); the block sums are then accumulated *exactly* as a list of non-overlapping
partials (Shewchuk 1997, the algorithm behind ``math.fsum``), so merging accumulators in any
order or grouping represents the same exact real number, and :func:`value` rounds it once.
"""

from __future__ import annotations

import math


def add(partials: list[float], x: float) -> list[float]:
    """Adds finite ``x`` to the exact sum ``partials`` (modified in place and returned)."""
    i = 0
    for y in partials:
        if abs(x) < abs(y):
            x, y = y, x
        hi = x + y
        lo = y - (hi - x)
        if lo:
            partials[i] = lo
            i += 1
        x = hi
    partials[i:] = [x]
    return partials


def merge(a: list[float], b: list[float]) -> list[float]:
    """A new exact sum equal to a + b."""
    out = list(a)
    for x in b:
        add(out, x)
    return out


def value(partials: list[float]) -> float:
    """The exact sum rounded once to the nearest float."""
    return math.fsum(partials)
