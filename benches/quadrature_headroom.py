"""How many quadrature nodes the batch metrics spend, against the fewest that would do.

On each of the paper's Example 1 polygons (r_1..r_10), for S shape samples (λ uniform in the
paper's box, seed 0), this prints:

- today: the lanes per sample opah's adaptive Gauss–Kronrod quadrature evaluates (32 per rule
  call, padding included), for the bending group (speed, κ², κ, |τ|) and the distance group
  (Σ‖r − P_i‖), from the core's own counters (``opah._core.batch_metrics_work``);
- opah's worst true error / request over the five integrals (default tier), against scipy's
  ``quad`` at 2e-14 on pieces split at the sign changes of τ;
- oracle: on each starting piece, the fewest nodes n ≤ 64 of one Gauss–Legendre rule whose
  true error is within the piece's share of a quarter of the request (every integral of the
  group; the shares sum to it), a piece that no n ≤ 64 meets being halved, each half with half
  its share. The bending group starts from the core's pieces (0.5, τ's sign changes, 0.05 and
  0.95 near a slow end); the distance group from the better of [0, 1] and its halves. Lanes
  are n rounded up to a multiple of 8 (one AVX-512 vector) per piece;
- bound: the same, but n chosen by an a-priori error bound instead of the true error. For f
  analytic in the Bernstein ellipse E_ρ of the piece [a, b] with |f| ≤ M there, n-point
  Gauss–Legendre errs by at most h · 64/15 · M ρ^(−2(n−1)) / (ρ² − 1), h = (b − a)/2
  (Trefethen, *Approximation Theory and Approximation Practice*, Thm. 19.3). The integrands'
  singularities are the complex zeros of r′·r′, of (r′ × r″)·(r′ × r″) and of (r − P_i)·(r − P_i)
  (numpy's roots); ρ is tried at fractions of the nearest one's ellipse and M is the maximum
  of |f| over 256 points of the ellipse. What a real kernel would need beyond this (zeros or
  lower bounds of those polynomials per sample, a rigorous M) is not counted. A sample whose
  bound certifies nothing (such a zero on the real segment, as near a cusp) keeps today's
  lanes for that group ("fallback" counts them).

today / oracle caps what any sharper error control could save in nodes at today's accuracy
(the oracle knows the answer); today / bound is what this bound would save.
Usage: ``python benches/quadrature_headroom.py [--samples 50]``; a few minutes at 50 samples
(the reference is scalar scipy).

``--cells G`` asks instead what a bound shared by a cell of λ could allow on r_4: the paper's
box cut into G³ cells, ``--samples`` λ drawn in each, and for each cell the largest of those
λ's bound nodes per half of [0, 1] (the bound above; optimistic, since a bound that holds for
the whole cell can only be larger). A cell with a λ whose τ changes sign inside (0, 1), or
whose bound certifies nothing with n ≤ 64, gets no certificate. Printed: those cells, and the
lanes per sample of the others, as the two groups' own rules and as one rule shared by all
five integrals (its n the larger of the two groups', per half).
"""

from __future__ import annotations

import argparse
import functools
import itertools
import math
import warnings

import numpy as np
from numpy.polynomial import polynomial as npoly
from scipy.integrate import IntegrationWarning, quad
from scipy.special import roots_legendre

import opah
from opah import _core
from opah.curve.reference import basis_polynomials
from opah.paper import polygon

REQUEST = np.array([1e-11, 1e-8, 1e-8, 1e-6, 1e-8])  # length, κ², κ, |τ|, O_d (default tier)
NAMES = ("length", "curvature_energy", "mean_curvature", "mean_abs_torsion", "distance_objective")
RULES = (4, 6, 8, 10, 12, 14, 16, 20, 24, 28, 32, 40, 48, 64)
GL = {n: roots_legendre(n) for n in RULES}


def power_coefficients(points, lam) -> np.ndarray:
    """(5, 3) power-form coefficients of r(t; λ) from the numpy reference's basis."""
    c = np.zeros((5, 3))
    for b, p in zip(basis_polynomials(lam), points, strict=True):
        c[: len(b.coef)] += np.outer(b.coef, p)
    return c


def derivatives(c) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(4, 3), (3, 3) and (2, 3) power-form coefficients of r′, r″ and r‴."""
    d1 = npoly.polyder(c, axis=0)
    d2 = npoly.polyder(d1, axis=0)
    return d1, d2, npoly.polyder(d2, axis=0)


def cross_and_triple(d1, d2, d3) -> tuple[list[np.ndarray], np.ndarray]:
    """The components of r′ × r″ and g = (r′ × r″)·r‴, as coefficient arrays."""
    cross = [
        npoly.polysub(npoly.polymul(d1[:, j], d2[:, k]), npoly.polymul(d1[:, k], d2[:, j]))
        for j, k in ((1, 2), (2, 0), (0, 1))
    ]
    g = functools.reduce(npoly.polyadd, [npoly.polymul(cross[i], d3[:, i]) for i in range(3)])
    return cross, g


def zeros(p) -> np.ndarray:
    p = np.trim_zeros(np.asarray(p, dtype=float), "b")
    return npoly.polyroots(p) if len(p) > 1 else np.array([])


def integrands(c, points):
    d1, d2, d3 = derivatives(c)

    def bending(t):
        a, b, g = (npoly.polyval(t, d).T for d in (d1, d2, d3))
        s = np.linalg.norm(a, axis=-1)
        cr = np.cross(a, b)
        n = np.linalg.norm(cr, axis=-1)
        with np.errstate(divide="ignore", invalid="ignore"):
            k = np.where(s > 0, n / s**3, 0.0)
            tau = np.where(n > 0, np.einsum("...i,...i", cr, g) / n**2, 0.0)
        return np.stack([s, k * k, k, np.abs(tau)])

    def distance(t):
        r = npoly.polyval(t, c).T
        return sum(np.linalg.norm(r - p, axis=-1) for p in points)[None]

    return bending, distance


def starting_pieces(c, points) -> list[float]:
    """The core's starting breaks of the bending group: 0.5, τ's sign changes, slow ends."""
    d1, d2, d3 = derivatives(c)
    roots = zeros(cross_and_triple(d1, d2, d3)[1])
    breaks = {0.0, 0.5, 1.0} | {
        float(r.real) for r in roots if abs(r.imag) < 1e-9 and 0 < r.real < 1
    }
    legs = sum(np.linalg.norm(points[i + 1] - points[i]) for i in range(3))
    if np.linalg.norm(d1[0]) < 0.25 * legs:
        breaks.add(0.05)
    if np.linalg.norm(d1.sum(axis=0)) < 0.25 * legs:
        breaks.add(0.95)
    return sorted(breaks)


def reference(f, a, b, components) -> np.ndarray:
    """∫_a^b of each component by scipy's quad at 2e-14 relative."""

    def component(t, k):
        return f(np.array([t]))[k, 0]

    return np.array(
        [
            quad(component, a, b, args=(k,), epsabs=0, epsrel=2e-14, limit=500)[0]
            for k in range(components)
        ]
    )


def gauss(f, a, b, n) -> np.ndarray:
    x, w = GL[n]
    return f(0.5 * (a + b) + 0.5 * (b - a) * x) @ w * 0.5 * (b - a)


def piece_lanes(f, a, b, ref, budget, depth=8) -> float:
    """Lanes of the smallest rule whose error on [a, b] is within budget; else both halves'."""
    for n in RULES:
        if np.all(np.abs(gauss(f, a, b, n) - ref) <= budget):
            return 8 * math.ceil(n / 8)
    if depth == 0:
        return math.inf
    m = 0.5 * (a + b)
    halves = [(a, m), (m, b)]
    return sum(
        piece_lanes(f, u, v, reference(f, u, v, len(ref)), budget / 2, depth - 1) for u, v in halves
    )


def oracle(f, breaks, request, components) -> tuple[float, np.ndarray]:
    """Oracle lanes on the pieces of ``breaks`` (each piece gets an equal share of request / 4
    of the whole integral, so the errors' sum is within it), and the reference integrals."""
    refs = [reference(f, a, b, components) for a, b in itertools.pairwise(breaks)]
    total = np.sum(refs, axis=0)
    budget = request / 4 * np.abs(total) / len(refs)
    lanes = sum(
        piece_lanes(f, a, b, r, budget)
        for (a, b), r in zip(itertools.pairwise(breaks), refs, strict=True)
    )
    return lanes, total


def _square_sum(columns) -> np.ndarray:
    return functools.reduce(npoly.polyadd, [npoly.polymul(x, x) for x in columns])


def singular_polynomials(c, points):
    """Coefficients of q = r′·r′, n2 = (r′ × r″)·(r′ × r″), g = (r′ × r″)·r‴ and the four
    e_i = (r − P_i)·(r − P_i), e_0 and e_3 with their double zero at t = 0 and t = 1 divided out
    (‖r − P_0‖ = t √e_0 is analytic there)."""
    d1, d2, d3 = derivatives(c)
    cross, g = cross_and_triple(d1, d2, d3)
    q = _square_sum(d1.T)
    n2 = _square_sum(cross)
    e = [_square_sum([npoly.polysub(c[:, k], [p[k]]) for k in range(3)]) for p in points]
    e[0] = npoly.polydiv(e[0], [0.0, 0.0, 1.0])[0]
    e[3] = npoly.polydiv(e[3], [1.0, -2.0, 1.0])[0]
    return q, n2, g, e


def bending_modulus(q, n2, g, z) -> np.ndarray:
    """(4, m) |speed|, |κ²|, |κ|, |τ| of the continued integrands at complex points z."""
    aq, an2, ag = (np.abs(npoly.polyval(z, p)) for p in (q, n2, g))
    return np.stack([np.sqrt(aq), an2 / aq**3, np.sqrt(an2) / aq**1.5, ag / an2])


def distance_modulus(e, z) -> np.ndarray:
    """(1, m) bound of |Σ‖r − P_i‖| continued to complex points z."""
    root = [np.sqrt(np.abs(npoly.polyval(z, ei))) for ei in e]
    return (root[0] * np.abs(z) + root[1] + root[2] + root[3] * np.abs(1 - z))[None]


UNIT_CIRCLE = np.exp(2j * np.pi * np.arange(256) / 256)
RHO_FRACTIONS = (0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95)


def ellipse_rho(z, a, b) -> np.ndarray:
    """ρ of the Bernstein ellipse of [a, b] through each point z."""
    u = (np.asarray(z, dtype=complex) - 0.5 * (a + b)) / (0.5 * (b - a))
    s = np.sqrt(u - 1) * np.sqrt(u + 1)
    return np.maximum(np.abs(u + s), np.abs(u - s))


def bound_nodes(modulus, singular, a, b, budget) -> float:
    """Fewest Gauss–Legendre nodes the ellipse bound certifies within budget on [a, b]."""
    nearest = min(float(ellipse_rho(singular, a, b).min()) if len(singular) else 50.0, 50.0)
    if nearest <= 1.0 + 1e-9:
        return math.inf
    c, h = 0.5 * (a + b), 0.5 * (b - a)
    best = math.inf
    for fraction in RHO_FRACTIONS:
        rho = 1 + fraction * (nearest - 1)
        w = rho * UNIT_CIRCLE
        big = modulus(c + h * 0.5 * (w + 1 / w)).max(axis=1)
        with np.errstate(divide="ignore"):
            n = 1 + np.log(h * 64 / 15 * big / ((rho**2 - 1) * budget)) / (2 * np.log(rho))
        best = min(best, max(1, math.ceil(float(np.max(n)))))
    return best


def bound_lanes(modulus, singular, a, b, budget, depth=12) -> float:
    n = bound_nodes(modulus, singular, a, b, budget)
    if n <= 64:
        return 8 * math.ceil(n / 8)
    if depth == 0:
        return math.inf
    m = 0.5 * (a + b)
    return sum(
        bound_lanes(modulus, singular, u, v, budget / 2, depth - 1) for u, v in ((a, m), (m, b))
    )


def bound(c, points, breaks, total_b, total_d) -> np.ndarray:
    """The ellipse bound's lanes (bending, distance), with the oracle's shares of the request."""
    q, n2, g, e = singular_polynomials(c, points)
    near_b = np.concatenate([zeros(q), zeros(n2)])
    near_d = np.concatenate([zeros(ei) for ei in e])

    def bend(z):
        return bending_modulus(q, n2, g, z)

    def dist(z):
        return distance_modulus(e, z)

    share_b = REQUEST[:4] / 4 * np.abs(total_b) / (len(breaks) - 1)
    lanes_b = sum(bound_lanes(bend, near_b, a, b, share_b) for a, b in itertools.pairwise(breaks))
    share_d = REQUEST[4:] / 4 * np.abs(total_d)
    whole = bound_lanes(dist, near_d, 0.0, 1.0, share_d)
    halves = sum(bound_lanes(dist, near_d, a, b, share_d / 2) for a, b in ((0.0, 0.5), (0.5, 1.0)))
    return np.array([lanes_b, min(whole, halves)])


def cell_lanes(cells: int, per_cell: int) -> None:
    """The ``--cells`` report (see the module docstring)."""
    points = polygon(1, "r_4")
    lo, hi = np.array([-2.0, -1.0, -1.0]), np.array([1.0, 2.0, 3.0])
    rng = np.random.default_rng(0)
    x, w = GL[32]
    halves = ((0.0, 0.5), (0.5, 1.0))
    separate, shared, refused, total = 0.0, 0.0, 0, 0
    for idx in itertools.product(range(cells), repeat=3):
        total += 1
        cell_lo = lo + (hi - lo) * np.array(idx) / cells
        lams = cell_lo + (hi - lo) / cells * rng.uniform(1e-6, 1 - 1e-6, size=(per_cell, 3))
        nb, nd = np.zeros(2), np.zeros(2)
        kink = False
        for lam in lams:
            c = power_coefficients(points, lam)
            bending, distance = integrands(c, points)
            q, n2, g, e = singular_polynomials(c, points)
            if any(abs(r.imag) < 1e-9 and 0 < r.real < 1 for r in zeros(g)):
                kink = True
                break
            near_b = np.concatenate([zeros(q), zeros(n2)])
            near_d = np.concatenate([zeros(ei) for ei in e])
            total_b = bending(0.5 + 0.5 * x) @ w * 0.5
            total_d = distance(0.5 + 0.5 * x) @ w * 0.5
            share_b = REQUEST[:4] / 4 * np.abs(total_b) / 2
            share_d = REQUEST[4:] / 4 * np.abs(total_d) / 2
            for i, (a, b) in enumerate(halves):
                nb[i] = max(
                    nb[i],
                    bound_nodes(
                        functools.partial(bending_modulus, q, n2, g), near_b, a, b, share_b
                    ),
                )
                nd[i] = max(
                    nd[i],
                    bound_nodes(functools.partial(distance_modulus, e), near_d, a, b, share_d),
                )
        if kink or max(nb.max(), nd.max()) > 64:
            refused += 1
            continue
        separate += sum(8 * math.ceil(n / 8) for n in (*nb, *nd))
        shared += sum(8 * math.ceil(max(u, v) / 8) for u, v in zip(nb, nd, strict=True))
    kept = total - refused
    work = _core.batch_metrics_work(points, opah.sample_shapes(20_000, seed=0), "nonnegative")
    today = 32 * (work["bending_rules"] + work["distance_rules"]) / work["samples"]
    print(
        f"r_4, {cells}³ cells of the paper's box, {per_cell} λ each: {refused} of {total} without a certificate"
    )
    if kept:
        print(
            f"  the others: {separate / kept:.1f} lanes per sample as two groups, {shared / kept:.1f}"
            f" as one shared rule (today: {today:.1f})"
        )


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=50)
    ap.add_argument("--cells", type=int, default=0, help="G: the λ-cell report on r_4 (G³ cells)")
    args = ap.parse_args()
    if args.cells:
        cell_lanes(args.cells, args.samples)
        return
    warnings.simplefilter("ignore", IntegrationWarning)  # quad's roundoff note at 2e-14
    shapes = opah.sample_shapes(args.samples, seed=0)
    print(f"lanes per sample over {args.samples} λ (bending + distance), and opah's worst error")
    totals = np.zeros((3, 2))
    for k in range(1, 11):
        points = polygon(1, f"r_{k}")
        got = opah.batch_metrics(points, shapes)
        work = _core.batch_metrics_work(points, shapes, "nonnegative")
        lanes = np.zeros((3, 2))  # today, bound, oracle
        lanes[0] = 32 * np.array([work["bending_rules"], work["distance_rules"]]) / work["samples"]
        worst = np.zeros(5)
        fallback = 0
        for s, lam in enumerate(shapes):
            c = power_coefficients(points, lam)
            bending, distance = integrands(c, points)
            breaks = starting_pieces(c, points)
            lanes_b, rb = oracle(bending, breaks, REQUEST[:4], 4)
            lanes_d, rd = min(
                (oracle(distance, br, REQUEST[4:], 1) for br in ([0.0, 1.0], [0.0, 0.5, 1.0])),
                key=lambda lr: lr[0],
            )
            lanes[2] += np.array([lanes_b, lanes_d]) / len(shapes)
            # Where the bound certifies nothing (a zero of r′·r′ or of (r′ × r″)·(r′ × r″) on the
            # real segment, as near a cusp), the sample falls back to today's adaptive rule.
            ellipse = bound(c, points, breaks, rb, rd)
            if not np.all(np.isfinite(ellipse)):
                one = _core.batch_metrics_work(points, shapes[s : s + 1], "nonnegative")
                alone = 32 * np.array([one["bending_rules"], one["distance_rules"]])
                ellipse = np.where(np.isfinite(ellipse), ellipse, alone)
                fallback += 1
            lanes[1] += ellipse / len(shapes)
            ref = np.concatenate([rb, rd])
            err = np.abs(np.array([got[name][s] for name in NAMES]) - ref) / np.abs(ref) / REQUEST
            worst = np.maximum(worst, err)
        totals += lanes / 10
        print(
            f"  r_{k:<2} "
            + row(lanes)
            + f"   fallback {fallback}   worst error/request "
            + " ".join(f"{e:.0e}" for e in worst)
        )
    print("  mean " + row(totals))
    print(f"  (worst error/request per integral: {', '.join(NAMES)})")


def row(lanes) -> str:
    today, ellipse, best = (f"{a:6.1f} + {b:5.1f}" for a, b in lanes)
    ratios = lanes[0].sum() / lanes[1].sum(), lanes[0].sum() / lanes[2].sum()
    return f" today {today}   bound {ellipse}   oracle {best}   today/bound {ratios[0]:4.2f}  today/oracle {ratios[1]:4.2f}"


if __name__ == "__main__":
    main()
