"""The margin decision of the λ = 0 curves (the CBC table's "valid" and the chord stage's
answer): a clearance below the margin is never called clear, and one more than the
tolerance above it always is.

Independent values, exact: the polygons are straight with their inner points at the thirds
(start 0, goal 3k·s on the x axis, k an integer and s a power of two, so every control
point is a float64 exactly) and their λ = 0 curve is the segment start→goal itself,
r(t) = start + t·(goal − start). A point obstacle at (x₀, h, 0) with 0 ≤ x₀ ≤ goal is then
at distance exactly h from it (the foot of the perpendicular is on the segment), a sphere
of radius r there at h − r, and the clearance is that minus the tool radius ρ: computed in
:class:`fractions.Fraction`, with no rounding. The margins are the float64 values nearest
that truth, a few ulps either side, and steps of a quarter of the tolerance either side, at
three scales.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest

import opah
from opah.planning.baseline import cbc_table

# The certified test's tolerance is 1e-9 × the polygon's size (the core's default); a
# clearance this far above the margin (× the chord) is past any bracket it leaves open.
TOL = 1e-9


def _straight(k: int, s: float) -> np.ndarray:
    return np.array([[0.0, 0, 0], [k * s, 0, 0], [2 * k * s, 0, 0], [3 * k * s, 0, 0]])


def _margins(truth: Fraction, chord: float) -> list[float]:
    """float64 margins around ``truth``: its nearest values ± 4 ulps, and ± j/4 tolerances."""
    t = float(truth)
    near = [t]
    for direction in (np.inf, -np.inf):
        m = t
        for _ in range(4):
            m = float(np.nextafter(m, direction))
            near.append(m)
    steps = [t + j * 0.25 * TOL * chord for j in range(-12, 13)]
    return [m for m in near + steps if m >= 0.0]


def _check(valid: bool, margin: float, truth: Fraction, chord: float, what: str) -> None:
    if valid:
        assert Fraction(margin) <= truth, f"{what}: called clear at {margin!r} > {float(truth)!r}"
    # The cautious side: only a clearance within the tolerance (doubled for the
    # clearance's own rounding) above the margin may be called invalid.
    if Fraction(margin) <= truth - Fraction(2 * TOL * chord):
        assert valid, f"{what}: called blocked at {margin!r}, truth {float(truth)!r}"


SCALES = [(3, 2.0**-10), (5, 1.0), (7, 2.0**20)]


@pytest.mark.parametrize(("k", "s"), SCALES)
@pytest.mark.parametrize("rho_frac", [0.0, 0.3])
@pytest.mark.parametrize("kind", ["point", "sphere"])
def test_the_cbc_table_never_calls_a_curve_below_the_margin_clear(k, s, rho_frac, kind):
    poly = _straight(k, s)
    chord = 3 * k * s
    h, r = 0.75 * chord, 0.25 * chord
    at = [1.25 * s, h, 0.0]
    if kind == "point":
        ob, dist = {"type": "point", "at": at}, Fraction(h)
    else:
        ob, dist = {"type": "sphere", "center": at, "radius": r}, Fraction(h) - Fraction(r)
    rho = rho_frac * float(dist)
    truth = dist - Fraction(rho)
    margins = _margins(truth, chord)
    base = opah.Scenario(start=poly[0], goal=poly[3], obstacles=[ob], tool_radius=rho)
    # One call with many polygons (the same segment in every row) and one per margin.
    polys = np.repeat(poly[None], 3, axis=0)
    for m in margins:
        sc = base.replace(margin=m)
        valid = cbc_table(sc, polys)["valid"]
        assert valid.dtype == bool and len(set(valid.tolist())) == 1
        _check(bool(valid[0]), m, truth, chord, f"cbc {kind} scale {s} ρ {rho}")


@pytest.mark.parametrize(("k", "s"), SCALES)
def test_the_chord_stage_never_answers_with_a_chord_below_the_margin(k, s):
    poly = _straight(k, s)
    chord = 3 * k * s
    h = 0.5 * chord
    rho = 0.125 * chord
    truth = Fraction(h) - Fraction(rho)
    ob = {"type": "point", "at": [2.5 * s, h, 0.0]}
    base = opah.Scenario(
        start=poly[0], goal=poly[3], obstacles=[ob], tool_radius=rho, candidates="chord"
    )
    np.testing.assert_array_equal(base.chord_polygon, poly)  # exact: the thirds are floats
    for m in _margins(truth, chord)[::3]:
        r = opah.plan(base.replace(margin=m))
        assert r.status in ("ok", "infeasible"), r.reason
        _check(r.status == "ok", m, truth, chord, f"chord scale {s}")
        if r.status == "ok":
            # The clearance it reports is the certified minimum, within its tolerance.
            assert abs(Fraction(r.pair.clearance) - truth) <= Fraction(TOL * chord)
        else:
            assert "is blocked" in r.reason
