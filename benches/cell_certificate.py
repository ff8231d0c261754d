"""A rigorous error bound shared by a cell of λ, for one fixed Gauss–Legendre rule (a probe).

The batch metrics spend about 172 lanes per r_4 sample on adaptive Gauss–Kronrod rules and
their error estimates. One n-point Gauss–Legendre rule on each half of [0, 1], shared by all
five integrals, needs 64 and no estimate, but only where its error is known to be small. This
probe asks how often a *certificate* could say so for a whole cell of λ at once (so that its
cost is shared by the cell's samples).

For a piece [a, b] of half-width h and an integrand f analytic in the Bernstein ellipse E_ρ of
the piece with |f| ≤ M there, n-point Gauss–Legendre errs by at most
h · 64/15 · M ρ^(−2(n−1)) / (ρ² − 1) (Trefethen, *Approximation Theory and Approximation
Practice*, Thm. 19.3). The integrands are √q, n₂/q³, √n₂/q^(3/2), g/n₂ and Σᵢ √eᵢ, with
q = r′·r′, n₂ = (r′ × r″)·(r′ × r″), g = (r′ × r″)·r‴, eᵢ = (r − Pᵢ)·(r − Pᵢ) (e₀ and e₃ with
their double zero at the ends divided out). So M and analyticity follow from lower and upper
bounds of |q|, |n₂| and |eᵢ| on E_ρ for every λ of the cell:

- E_ρ, the image of the annulus 1 ≤ |w| ≤ ρ under w ↦ c + h (w + 1/w)/2, is covered by K × M
  patches, each inside a disc D(z₀, δ);
- each of those scalar polynomials p(z; λ) is bounded on D(z₀, δ) × cell from its value at
  (z₀, λ_c), its Taylor terms in z (exact: p is a polynomial) and its terms in μ = λ − λ_c.
  r′ and r − Pᵢ are affine in λ, so q and eᵢ are quadratic in μ with scalar polynomial
  coefficients (bounded each, exactly); n₂ = c·c with c = r′ × r″ quadratic in μ: its first
  terms 2 c_c·Δc are bounded as scalar polynomials, only Δc·Δc through Hermitian norms.

Bounding n₂ through ‖r′ × r″‖ instead fails near the complex zeros of n₂ (where c·c is small
and c is not): that first version certified none of 8³ cells on r_4.

Printed per cell: whether every integral's bound over both halves is within half its request
relative to the smallest of the cell's integrals (six λ drawn in it, from ``opah.batch_metrics``),
the bound / request per integral, and for the drawn λ the largest true error / bound of the
fixed rule (against ``opah.Curve.metrics()``, whose own error is ~1e-13 relative, so the
error is divided by the larger of the bound and 1e-13 of the integral: above 1 is a bug). A cell is certified or not as a whole here;
a kernel would also send every sample whose τ changes sign inside (0, 1) to the adaptive rule.

Usage: ``python benches/cell_certificate.py [--polygon r_4] [--cells 8] [--limit 40]
[--nodes 32] [--patches 8 128]``; about a second per cell (numpy).
"""

from __future__ import annotations

import argparse
import itertools
import math

import numpy as np
from numpy.polynomial import polynomial as npoly
from scipy.special import roots_legendre

import opah
from opah.paper import polygon
from quadrature_headroom import NAMES, REQUEST, power_coefficients  # benches/, beside this

RHOS = (1.1, 1.15, 1.2, 1.3, 1.4, 1.6, 1.8, 2.0, 2.5, 3.0, 4.0)


def vder(v: np.ndarray) -> np.ndarray:
    """Derivative of a vector polynomial (rows: powers of z, columns: x, y, z)."""
    if len(v) <= 1:
        return np.zeros((1, 3))
    return np.array([k * v[k] for k in range(1, len(v))])


def vdot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a·b (bilinear, no conjugate) as a scalar polynomial."""
    out = np.zeros(1)
    for k in range(3):
        out = npoly.polyadd(out, npoly.polymul(a[:, k], b[:, k]))
    return out


def _pad(v: np.ndarray, n: int) -> np.ndarray:
    return np.pad(v, ((0, n - len(v)), (0, 0)))


def vcross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    cols = [
        npoly.polysub(npoly.polymul(a[:, j], b[:, k]), npoly.polymul(a[:, k], b[:, j]))
        for j, k in ((1, 2), (2, 0), (0, 1))
    ]
    n = max(len(c) for c in cols)
    return np.stack([np.pad(c, (0, n - len(c))) for c in cols], axis=1)


def vadd(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    n = max(len(a), len(b))
    return _pad(a, n) + _pad(b, n)


def divide_by_z_minus_1(v: np.ndarray) -> np.ndarray:
    """Quotient of v(z) by (z − 1) (v(1) = 0 in exact arithmetic), by synthetic division."""
    out = np.zeros((len(v) - 1, 3))
    acc = np.zeros(3)
    for k in range(len(v) - 1, 0, -1):
        acc = acc + v[k]
        out[k - 1] = acc
    return out


def vsup(v: np.ndarray, z: np.ndarray, d: float) -> np.ndarray:
    """Upper bound of the Hermitian norm of v on each disc D(z, d) (Taylor, exact)."""
    total, deriv, fact = 0.0, v, 1.0
    for m in range(len(v)):
        val = np.zeros((len(z), 3), complex)
        for row in deriv[::-1]:
            val = val * z[:, None] + row
        total = total + d**m / fact * np.sqrt(np.sum(np.abs(val) ** 2, axis=1))
        deriv, fact = vder(deriv), fact * (m + 1)
    return total


def value_and_spread(p: np.ndarray, z: np.ndarray, d: float) -> tuple[np.ndarray, np.ndarray]:
    """|p(z)| and an upper bound of |p − p(z)| on each disc D(z, d), p a scalar polynomial."""
    p = np.atleast_1d(p)
    spread, deriv, fact = 0.0, p, 1.0
    for m in range(1, len(p)):
        deriv, fact = npoly.polyder(deriv), fact * m
        spread = spread + d**m / fact * np.abs(npoly.polyval(z, deriv))
    return np.abs(npoly.polyval(z, p)), spread


def square_bounds(xc, xs, half, z, d) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper bounds of |x·x| on D(z, d) × cell, for x = xc + Σ μᵢ xs[i], |μᵢ| ≤ half[i]."""
    v0, spread = value_and_spread(vdot(xc, xc), z, d)
    dev = 0.0
    for i in range(3):
        a, sa = value_and_spread(vdot(xc, xs[i]), z, d)
        dev = dev + 2 * half[i] * (a + sa)
        for j in range(3):
            b, sb = value_and_spread(vdot(xs[i], xs[j]), z, d)
            dev = dev + half[i] * half[j] * (b + sb)
    return v0 - spread - dev, v0 + spread + dev


def piece_bound(points, base, terms, centre, half, a, b, nodes, patches) -> np.ndarray:
    """Error bound of the n-point rule on [a, b] for each integral, valid over the whole cell
    (inf where no ρ of ``RHOS`` certifies it)."""
    k_r, k_t = patches
    cc = base + sum(centre[i] * terms[i] for i in range(3))
    d1, d2 = vder(cc), vder(vder(cc))
    d3 = vder(d2)
    b1 = [vder(t) for t in terms]
    b2 = [vder(x) for x in b1]
    b3 = [vder(x) for x in b2]
    cross_c = vcross(d1, d2)
    cross_1 = [vadd(vcross(b1[i], d2), vcross(d1, b2[i])) for i in range(3)]
    cross_2 = [[vcross(b1[i], b2[j]) for j in range(3)] for i in range(3)]
    shifted = {i: cc.copy() for i in (1, 2, 3)}  # r − P_i
    for i, v in shifted.items():
        v[0] = v[0] - points[i]
    distance_parts = [
        (cc[1:], [t[1:] for t in terms], "z"),  # (r − P0) / z
        (shifted[1], terms, None),
        (shifted[2], terms, None),
        (divide_by_z_minus_1(shifted[3]), [divide_by_z_minus_1(t) for t in terms], "1-z"),
    ]
    mid, h = 0.5 * (a + b), 0.5 * (b - a)
    best = np.full(5, np.inf)
    for rho in RHOS:
        radii = 1 + (rho - 1) * (np.arange(k_r) + 0.5) / k_r
        angles = 2 * np.pi * (np.arange(k_t) + 0.5) / k_t
        w = (radii[:, None] * np.exp(1j * angles[None, :])).ravel()
        z = mid + h * 0.5 * (w + 1 / w)
        # |dz/dw| = h |1 − 1/w²| / 2 ≤ h on the annulus; 10 % more for the chords.
        d = 1.1 * h * math.hypot(0.5 * (rho - 1) / k_r, rho * math.pi / k_t)
        q_lo, q_hi = square_bounds(d1, b1, half, z, d)
        v0, spread = value_and_spread(vdot(cross_c, cross_c), z, d)
        dev, dc = 0.0, 0.0
        for i in range(3):
            s, ss = value_and_spread(vdot(cross_c, cross_1[i]), z, d)
            dev = dev + 2 * half[i] * (s + ss)
            dc = dc + half[i] * vsup(cross_1[i], z, d)
            for j in range(3):
                s, ss = value_and_spread(vdot(cross_c, cross_2[i][j]), z, d)
                dev = dev + 2 * half[i] * half[j] * (s + ss)
                dc = dc + half[i] * half[j] * vsup(cross_2[i][j], z, d)
        dev = dev + dc * dc
        n_lo, n_hi = v0 - spread - dev, v0 + spread + dev
        g_hi = (vsup(cross_c, z, d) + dc) * (
            vsup(d3, z, d) + sum(half[i] * vsup(b3[i], z, d) for i in range(3))
        )
        m = np.full(5, np.inf)
        if np.all(q_lo > 0):
            m[0] = np.sqrt(q_hi).max()
            m[1] = (n_hi / q_lo**3).max()
            if np.all(n_lo > 0):
                m[2] = (np.sqrt(n_hi) / q_lo**1.5).max()
                m[3] = (g_hi / n_lo).max()
        dist = 0.0
        for xc, xs, factor in distance_parts:
            lo, hi = square_bounds(xc, xs, half, z, d)
            if not np.all(lo > 0):
                dist = np.inf
                break
            f = {None: 1.0, "z": np.abs(z) + d, "1-z": np.abs(1 - z) + d}[factor]
            dist = dist + f * np.sqrt(hi)
        m[4] = np.max(dist)
        best = np.minimum(best, h * 64 / 15 * m * rho ** (-2 * (nodes - 1)) / (rho**2 - 1))
    return best


def fixed_rule(points, lam, nodes) -> np.ndarray:
    """The five integrals by the n-point rule on each half of [0, 1] (numpy)."""
    x, w = roots_legendre(nodes)
    t = np.concatenate([0.25 + 0.25 * x, 0.75 + 0.25 * x])
    c = power_coefficients(points, lam)
    d1 = npoly.polyder(c, axis=0)
    d2 = npoly.polyder(d1, axis=0)
    d3 = npoly.polyder(d2, axis=0)
    a, b, g = (npoly.polyval(t, d).T for d in (d1, d2, d3))
    s = np.linalg.norm(a, axis=-1)
    cr = np.cross(a, b)
    n = np.linalg.norm(cr, axis=-1)
    k = n / s**3
    tau = np.abs(np.einsum("...i,...i", cr, g)) / n**2
    r = npoly.polyval(t, c).T
    dist = sum(np.linalg.norm(r - p, axis=-1) for p in points)
    return np.stack([s, k * k, k, tau, dist]) @ np.concatenate([w, w]) * 0.25


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", type=int, default=8, help="G: the paper's box cut into G³ cells")
    ap.add_argument("--limit", type=int, default=40, help="cells examined (a seeded random subset)")
    ap.add_argument("--nodes", type=int, default=32, help="Gauss–Legendre nodes per half")
    ap.add_argument("--patches", type=int, nargs=2, default=(8, 128), metavar=("RADIAL", "ANGULAR"))
    ap.add_argument("--polygon", default="r_4", help="one of Example 1's r_1 .. r_10")
    args = ap.parse_args()
    points = polygon(1, args.polygon)
    base = power_coefficients(points, (0.0, 0.0, 0.0))
    terms = [power_coefficients(points, e) - base for e in np.eye(3)]
    lo, hi = np.array([-2.0, -1.0, -1.0]), np.array([1.0, 2.0, 3.0])
    rng = np.random.default_rng(0)
    cells = list(itertools.product(range(args.cells), repeat=3))
    rng.shuffle(cells)
    certified, worst_ratio = 0, 0.0
    print(f"{args.polygon}, {args.cells}³ cells of the paper's box, {args.nodes} nodes per half")
    print(
        "cell         certified  bound / request (length, κ², κ, |τ|, O_d)     true error / bound"
    )
    for idx in cells[: args.limit]:
        cell_lo = lo + (hi - lo) * np.array(idx) / args.cells
        cell_hi = cell_lo + (hi - lo) / args.cells
        centre, half = 0.5 * (cell_lo + cell_hi), 0.5 * (cell_hi - cell_lo)
        bound = sum(
            piece_bound(points, base, terms, centre, half, a, b, args.nodes, args.patches)
            for a, b in ((0.0, 0.5), (0.5, 1.0))
        )
        lams = cell_lo + (cell_hi - cell_lo) * rng.uniform(1e-6, 1 - 1e-6, size=(6, 3))
        got = opah.batch_metrics(points, lams)
        smallest = np.abs(np.array([got[k] for k in NAMES])).min(axis=1)
        ratio = bound / (REQUEST * smallest)
        ok = bool(np.all(ratio <= 0.5))
        certified += ok
        true = ""
        if ok:
            # The reference resolves ~1e-13 relative (and the rule's own rounding ~1e-15): a
            # bound below that is compared with that floor instead.
            r = 0.0
            for lam in lams:
                ref = np.array([opah.Curve(points, shape=lam).metrics()[k] for k in NAMES])
                err = np.abs(fixed_rule(points, lam, args.nodes) - ref)
                r = max(r, float(np.max(err / np.maximum(bound, 1e-13 * np.abs(ref)))))
            worst_ratio = max(worst_ratio, r)
            true = f"{r:.1e}"
        print(f"{idx!s:<12} {ok!s:<10} {np.array2string(ratio, precision=1):<45} {true}")
    print(
        f"{certified} of {min(args.limit, len(cells))} cells certified;"
        f" largest true error / bound over their λ: {worst_ratio:.1e}"
    )


if __name__ == "__main__":
    main()
