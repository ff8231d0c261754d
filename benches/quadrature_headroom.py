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
  are n rounded up to a multiple of 8 (one AVX-512 vector) per piece.

today / oracle bounds what any sharper error control could save in nodes at today's accuracy
(the oracle knows the answer; a real error estimate must find n without it, and with a margin).
Usage: ``python benches/quadrature_headroom.py [--samples 50]``. Takes a few minutes at the
samples (the reference is scalar scipy).
"""

from __future__ import annotations

import argparse
import itertools
import math
import warnings

import numpy as np
from numpy.polynomial import polynomial as npoly
from scipy.integrate import IntegrationWarning, quad
from scipy.special import roots_legendre

import opah
from opah import _core
from opah.paper import polygon
from opah.reference import basis_polynomials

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


def integrands(c, points):
    d1 = npoly.polyder(c, axis=0)
    d2 = npoly.polyder(d1, axis=0)
    d3 = npoly.polyder(d2, axis=0)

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
    d1 = npoly.polyder(c, axis=0)
    d2 = npoly.polyder(d1, axis=0)
    d3 = npoly.polyder(d2, axis=0)
    triple = np.zeros(1)
    for i, j, k in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
        cross = npoly.polysub(npoly.polymul(d1[:, j], d2[:, k]), npoly.polymul(d1[:, k], d2[:, j]))
        triple = npoly.polyadd(triple, npoly.polymul(cross, d3[:, i]))
    triple = np.trim_zeros(triple, "b")
    roots = npoly.polyroots(triple) if len(triple) > 1 else np.array([])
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


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=50)
    args = ap.parse_args()
    warnings.simplefilter("ignore", IntegrationWarning)  # quad's roundoff note at 2e-14
    shapes = opah.sample_shapes(args.samples, seed=0)
    print(f"lanes per sample over {args.samples} λ (bending + distance), and opah's worst error")
    totals = np.zeros(4)
    for k in range(1, 11):
        points = polygon(1, f"r_{k}")
        got = opah.batch_metrics(points, shapes)
        work = _core.batch_metrics_work(points, shapes, "nonnegative")
        today = 32 * np.array([work["bending_rules"], work["distance_rules"]]) / work["samples"]
        best = np.zeros(2)
        worst = np.zeros(5)
        for s, lam in enumerate(shapes):
            c = power_coefficients(points, lam)
            bending, distance = integrands(c, points)
            lanes_b, rb = oracle(bending, starting_pieces(c, points), REQUEST[:4], 4)
            lanes_d, rd = min(
                (oracle(distance, br, REQUEST[4:], 1) for br in ([0.0, 1.0], [0.0, 0.5, 1.0])),
                key=lambda lr: lr[0],
            )
            best += np.array([lanes_b, lanes_d]) / len(shapes)
            ref = np.concatenate([rb, rd])
            err = np.abs(np.array([got[name][s] for name in NAMES]) - ref) / np.abs(ref) / REQUEST
            worst = np.maximum(worst, err)
        totals += np.concatenate([today, best]) / 10
        print(
            f"  r_{k:<2}  today {today[0]:6.1f} + {today[1]:5.1f}   oracle {best[0]:6.1f} + {best[1]:5.1f}"
            f"   today/oracle {today.sum() / best.sum():4.2f}   worst error/request "
            + " ".join(f"{e:.0e}" for e in worst)
        )
    print(
        f"  mean  today {totals[0]:6.1f} + {totals[1]:5.1f}   oracle {totals[2]:6.1f} + {totals[3]:5.1f}"
        f"   today/oracle {totals[:2].sum() / totals[2:].sum():4.2f}"
    )
    print(f"  (worst error/request per integral: {', '.join(NAMES)})")


if __name__ == "__main__":
    main()
