"""The margin test with a tool radius is exact: a curve whose clearance (distance − ρ) is
below the margin by less than an ulp is still not called clear, whichever way m + ρ rounds.

Reference, exact: a straight polygon with its inner points at the thirds (0, k·s, 2k·s,
3k·s on the x axis, s a power of two) whose λ = 0 curve is the segment itself, and a point
or a sphere beside it at (1.5·k·s, h, 0), so the distance is h or h − r exactly and the
clearance h (− r) − ρ is computed in :class:`fractions.Fraction`. The margins are the
float64 values nearest the clearance and two ulps either side: the ones a rounded m + ρ or
a rounded distance − ρ could misjudge.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np

import opah
from opah.scene import Point, Scene, Sphere


def _cases(n: int, seed: int):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        k, s = int(rng.integers(1, 50)), 2.0 ** int(rng.integers(-20, 21))
        poly = np.array([[0.0, 0, 0], [k * s, 0, 0], [2 * k * s, 0, 0], [3 * k * s, 0, 0]])
        h = float(rng.uniform(0.1, 2.0)) * 3 * k * s
        at = [1.5 * k * s, h, 0.0]
        if rng.random() < 0.5:
            # |foot − at| = √(h²) rounds to h exactly: the distance is computed without error.
            ob, dist, slop = Point(at), Fraction(h), Fraction(0)
        else:
            # The sphere's box and distance round h − r once (its lower face is cy − r to
            # nearest), which can put them half an ulp above the truth; the certificate's
            # slack covers the curve's rounding only (see docs/mutation.md).
            r = float(rng.uniform(0.05, 0.9)) * h
            ob, dist = Sphere(at, r), Fraction(h) - Fraction(r)
            slop = Fraction(float(np.spacing(float(dist))))
        rho = float(rng.uniform(0.0, 0.95)) * float(dist) if rng.random() < 0.8 else 0.0
        yield poly, Scene([ob]), rho, dist - Fraction(rho), slop


def _near(x: float, ulps: int) -> list[float]:
    out = [x]
    for direction in (np.inf, -np.inf):
        m = x
        for _ in range(ulps):
            m = float(np.nextafter(m, direction))
            out.append(m)
    return out


def test_a_clearance_an_ulp_below_the_margin_is_never_called_clear():
    zero = np.zeros((1, 3))
    clear = blocked = 0
    for poly, scene, rho, truth, slop in _cases(400, seed=7):
        for m in _near(float(truth), 2):
            valid = bool(opah.check_obstacles(poly, zero, scene, margin=m, tool_radius=rho)[0])
            v = float(opah.batch_clearance(poly, zero, scene, rho, m)[0])
            assert valid == (v >= m)
            if valid:
                # The value is a certified lower bound of the clearance, so ≤ the truth.
                assert Fraction(m) <= truth + slop, (m, v, rho, truth)
                assert Fraction(v) <= truth + slop, (m, v, rho, truth)
                clear += 1
            else:
                blocked += 1
    # Both verdicts occur at these margins (the truth itself is a float about half the time).
    assert clear > 100 and blocked > 100, (clear, blocked)
