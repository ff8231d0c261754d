"""No false "clear" beside an obstacle computed from numbers far larger than the curve.

A sphere, capsule, box, convex hull or mesh of size 10⁸…10¹⁵ whose surface passes a few
units from a 10-unit curve: its distance is computed from numbers of that size, so rounding
errs by ulps of 10¹², not of the curve (half an ulp of 10¹² is 6e-5). The certificate must
allow for that, and only beside such an obstacle.

Reference, exact: the polygon is straight, its inner points at the thirds (x = 0, k·s, 2k·s,
3k·s, all at height y₀), so its λ = 0 curve is the segment itself, and every obstacle is
placed so that the segment's nearest points are on a flat face or a round side:
- a sphere or a capsule parallel to the segment: the distance is √(cy² + cz²) − r, whose
  comparisons with a float are decided exactly on squares in :class:`fractions.Fraction`;
- an axis-aligned box, a hull or a mesh whose face y = f lies under the segment: y₀ − f;
- one tilted triangle: the distance² of the segment's ends to its plane.
The margins are the floats around the truth, and steps of a quarter ulp of the obstacle's
size either side of it: every one below the truth must read as blocked. A curve may be
called blocked at a clearance a few ulps of the obstacle's size above the margin (the
allowance, 16 ε × its size), but it is clear at 10⁻¹³ of the size below the truth.
"""

from __future__ import annotations

from decimal import Decimal, getcontext
from fractions import Fraction

import numpy as np
import pytest

import opah
from opah.scene import Box, Capsule, ConvexHull, Mesh, Point, Scene, Sphere

getcontext().prec = 60

SIZES = [1e8, 1e10, 1e12, 1e14, 1e15]
ZERO = np.zeros((1, 3))


class Truth:
    """The exact clearance: either T = √S − c (a round side, S and c exact) or T = S."""

    def __init__(self, s: Fraction, c: Fraction | None):
        self.s, self.c = s, c

    def at_least(self, v: float) -> bool:
        """truth ≥ v, decided exactly."""
        if self.c is None:
            return self.s >= Fraction(v)
        w = Fraction(v) + self.c
        return w <= 0 or w * w <= self.s

    def approx(self) -> float:
        if self.c is None:
            return float(self.s)
        root = Decimal(self.s.numerator).sqrt() / Decimal(self.s.denominator).sqrt()
        return float(root - Decimal(self.c.numerator) / Decimal(self.c.denominator))


def _polygon(k: int, y0: float) -> np.ndarray:
    return np.array([[i * k * 0.5, y0, 0.0] for i in range(4)])


def _box_mesh(lo, hi):
    """The 8 corners of [lo, hi] and its 12 triangles (two per face)."""
    v = np.array(
        [[(lo, hi)[i & 1][0], (lo, hi)[i >> 1 & 1][1], (lo, hi)[i >> 2 & 1][2]] for i in range(8)]
    )
    f = [[0, 2, 1], [1, 2, 3], [4, 5, 6], [5, 7, 6], [0, 1, 4], [1, 5, 4],
         [2, 6, 3], [3, 6, 7], [0, 4, 2], [2, 4, 6], [1, 3, 5], [3, 7, 5]]  # fmt: skip
    return v, np.array(f)


def _case(kind: str, size: float, rng: np.random.Generator):
    """(polygon, obstacle, exact distance, chord): the obstacle's surface a few units away."""
    k = int(rng.integers(2, 8))
    chord = 1.5 * k
    y0 = float(rng.uniform(-2.0, 2.0))
    poly = _polygon(k, y0)
    gap = float(rng.uniform(0.5, 3.0))
    x0 = 0.5 * chord
    if kind in ("sphere", "capsule"):
        # Centre off two axes, so that its distance rounds (√(cy² + cz²) is inexact).
        ang = float(rng.uniform(0.2, 1.3))
        r = size * float(rng.uniform(0.5, 1.0))
        cy, cz = y0 + (r + gap) * np.cos(ang), (r + gap) * np.sin(ang)
        s = (Fraction(cy) - Fraction(y0)) ** 2 + Fraction(cz) ** 2
        if kind == "sphere":
            ob = Sphere([x0, cy, cz], r)
        else:
            ob = Capsule([-size, cy, cz], [size, cy, cz], r)
        return poly, ob, (s, Fraction(r)), chord
    # A flat face y = f under the segment; the body reaches `size` down and sideways.
    f = y0 - gap
    lo, hi = [-size, f - 2 * size, -size], [size, f, size]
    if kind == "box":
        centre = [0.0, f - size, 0.0]
        ob = Box(centre, [size, size, size])
        # The box's top face is centre + size, rounded: its truth is that face exactly.
        face = Fraction(centre[1]) + Fraction(size)
        return poly, ob, (Fraction(y0) - face, None), chord
    v, faces = _box_mesh(lo, hi)
    ob = ConvexHull(v) if kind == "hull" else Mesh(v, faces)
    return poly, ob, (Fraction(y0) - Fraction(f), None), chord


def _margins(truth: Truth, rho: float, size: float) -> list[float]:
    """Margins around the clearance: its nearest floats ± 3 ulps, ± j/4 ulps of `size`."""
    t = truth.approx() - rho
    out = [t]
    for direction in (np.inf, -np.inf):
        m = t
        for _ in range(3):
            m = float(np.nextafter(m, direction))
            out.append(m)
    q = 0.25 * float(np.spacing(size))
    out += [t + j * q for j in range(-12, 13)]
    return [m for m in out if m >= 0.0]


def _scene(ob, crowded: bool) -> Scene:
    # Crowded: 60 far points as well, so that the scene has a hierarchy.
    if not crowded:
        return Scene([ob])
    far = [Point([1e3 + i, 1e3, 1e3]) for i in range(60)]
    return Scene([ob, *far])


KINDS = ["sphere", "capsule", "box", "hull", "mesh"]


@pytest.mark.parametrize("crowded", [False, True])
@pytest.mark.parametrize("kind", KINDS)
def test_a_huge_obstacle_never_makes_a_curve_below_the_margin_clear(kind, crowded):
    rng = np.random.default_rng(31 + KINDS.index(kind))
    cautious = 0
    for size in SIZES:
        for _ in range(6):
            poly, ob, (s, c), _chord = _case(kind, size, rng)
            dist = Truth(s, c)
            rho = float(rng.uniform(0.0, 0.4)) if rng.random() < 0.7 else 0.0
            # The clearance, distance − ρ, exactly.
            if c is None:
                truth = Truth(s - Fraction(rho), None)
            else:
                truth = Truth(s, c + Fraction(rho))
            scene = _scene(ob, crowded)
            for m in _margins(dist, rho, size):
                v = float(opah.batch_clearance(poly, ZERO, scene, rho, m)[0])
                valid = bool(opah.check_obstacles(poly, ZERO, scene, margin=m, tool_radius=rho)[0])
                assert valid == (v >= m)
                if valid:
                    assert truth.at_least(m), (kind, size, m, v, rho)
                    assert truth.at_least(v), (kind, size, m, v, rho)
            r = opah.clearance(opah.Curve(poly, (0.0, 0.0, 0.0)), scene, tool_radius=rho)
            assert truth.at_least(r.lower_bound), (kind, size, r, rho)
            # The cautious side: clear once the margin is well inside the allowance.
            m = truth.approx() - 1e-13 * size - 1e-6
            if m > 0.0:
                assert opah.check_obstacles(poly, ZERO, scene, margin=m, tool_radius=rho)[0], (
                    kind,
                    size,
                    m,
                )
                assert r.lower_bound >= m, (kind, size, r, m)
                cautious += 1
    # The cautious side was checked at the sizes up to 10¹² (6 cases each).
    assert cautious >= 18


def test_a_huge_tilted_triangle_never_makes_a_curve_below_the_margin_clear():
    """A surface mesh of one triangle of size 10⁸…10¹⁵ whose tilted plane passes 1–3 units
    from the segment: the segment's nearest points are its ends (the distance to a plane is
    affine along it, and it does not cross), their feet inside the triangle; the distance²
    to the float vertices' plane is exact in Fraction."""
    rng = np.random.default_rng(5)
    poly = _polygon(2, 0.0)
    cautious = 0
    for size in SIZES:
        for _ in range(8):
            n = np.array([rng.uniform(-0.3, 0.3), 1.0, rng.uniform(-0.3, 0.3)])
            n /= np.linalg.norm(n)
            u = np.cross(n, [0.0, 0.0, 1.0])
            u /= np.linalg.norm(u)
            w = np.cross(n, u)
            q = -float(rng.uniform(1.0, 3.0)) * n
            v = np.array([q + size * (np.cos(a) * u + np.sin(a) * w) for a in (0.3, 2.4, 4.4)])
            scene = Scene([Mesh(v, [[0, 1, 2]], solid=False)])
            V = [[Fraction(x) for x in r] for r in v]
            e1, e2 = ([V[i][j] - V[0][j] for j in range(3)] for i in (1, 2))
            nn = [
                e1[1] * e2[2] - e1[2] * e2[1],
                e1[2] * e2[0] - e1[0] * e2[2],
                e1[0] * e2[1] - e1[1] * e2[0],
            ]
            d2 = min(
                sum(nn[j] * (Fraction(p[j]) - V[0][j]) for j in range(3)) ** 2
                / sum(x * x for x in nn)
                for p in (poly[0], poly[3])
            )
            truth = Truth(d2, Fraction(0))
            for m in _margins(truth, 0.0, size):
                v_m = float(opah.batch_clearance(poly, ZERO, scene, 0.0, m)[0])
                if v_m >= m:
                    assert truth.at_least(m) and truth.at_least(v_m), (size, m, v_m)
            r = opah.clearance(opah.Curve(poly, (0.0, 0.0, 0.0)), scene)
            assert truth.at_least(r.lower_bound), (size, r)
            m = truth.approx() - 1e-13 * size - 1e-6
            if m > 0.0:
                assert opah.check_obstacles(poly, ZERO, scene, margin=m)[0], (size, m)
                cautious += 1
    assert cautious >= 24
