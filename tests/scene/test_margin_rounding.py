"""The margin test is exact to the last bit: a curve whose clearance (distance − ρ) is below
the margin by less than an ulp is not called clear, whichever way m + ρ, the obstacle's box
or its distance rounds; and one clear by 1e-12 × the chord is.

Reference, exact: a straight polygon with its inner points at the thirds (0, k·s, 2k·s,
3k·s on the x axis, s a power of two) whose λ = 0 curve is the segment itself, and a point
or a sphere beside it at (1.5·k·s, h, 0), so the distance is h or h − r exactly and the
clearance h (− r) − ρ is computed in :class:`fractions.Fraction`. The margins are the
float64 values nearest the clearance and two ulps either side (the ones a rounded m + ρ, a
sphere's box face cy − r rounded to nearest, or a rounded distance − ρ could misjudge), and
one 1e-12 × the chord below it: far more than the few ulps the test allows for its own
rounding, far less than its tolerance (1e-9 × the polygon's size).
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
        chord = 3 * k * s
        poly = np.array([[0.0, 0, 0], [k * s, 0, 0], [2 * k * s, 0, 0], [chord, 0, 0]])
        h = float(rng.uniform(0.1, 2.0)) * chord
        at = [1.5 * k * s, h, 0.0]
        if rng.random() < 0.5:
            ob, dist = Point(at), Fraction(h)
        else:
            r = float(rng.uniform(0.05, 0.9)) * h
            ob, dist = Sphere(at, r), Fraction(h) - Fraction(r)
        rho = float(rng.uniform(0.0, 0.95)) * float(dist) if rng.random() < 0.8 else 0.0
        yield poly, Scene([ob]), rho, dist - Fraction(rho), chord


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
    clear = 0
    for poly, scene, rho, truth, chord in _cases(400, seed=7):
        below = float(truth - Fraction(1e-12 * chord))
        for m in [*_near(float(truth), 2), below]:
            valid = bool(opah.check_obstacles(poly, zero, scene, margin=m, tool_radius=rho)[0])
            v = float(opah.batch_clearance(poly, zero, scene, rho, m)[0])
            assert valid == (v >= m)
            if valid:
                # The value is a certified lower bound of the clearance, so ≤ the truth.
                assert Fraction(m) <= truth, (m, v, rho, truth)
                assert Fraction(v) <= truth, (m, v, rho, truth)
                clear += 1
            else:
                assert m != below, (m, v, rho, truth)
            # The exact minimum's certified lower bound, less ρ, decides the same way.
            curve = opah.Curve(poly, (0.0, 0.0, 0.0))
            r = opah.clearance(curve, scene, tool_radius=rho)
            assert Fraction(r.lower_bound) <= truth, (r, rho, truth)
            if r.is_valid(m):
                assert Fraction(m) <= truth
    assert clear >= 400
