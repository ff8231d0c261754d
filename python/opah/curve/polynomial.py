"""Small vector-polynomial helpers of the ruled surfaces (power basis, coefficients low → high).

Arrays are float64; vector coefficients are (k, 3), parameters t (n,).
"""

from __future__ import annotations

import numpy as np
from numpy.polynomial import polynomial as npoly


def pad3(a: np.ndarray) -> np.ndarray:
    """(k, d) → (k, 3), zero z for planar input."""
    if a.shape[1] == 3:
        return np.ascontiguousarray(a, dtype=np.float64)
    out = np.zeros((a.shape[0], 3))
    out[:, : a.shape[1]] = a
    return out


def horner(c: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Σ_k c_k t^k for vector coefficients c (k, 3) at t (n,) → (n, 3)."""
    out = np.tile(c[-1], (t.size, 1))
    for ck in c[-2::-1]:
        out = out * t[:, None] + ck
    return out


def deriv(c: np.ndarray) -> np.ndarray:
    """Coefficients of the derivative of a vector polynomial (k, 3) → (max(k-1, 1), 3)."""
    if len(c) == 1:
        return np.zeros((1, 3))
    return c[1:] * np.arange(1, len(c))[:, None]


def vec_dot(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Scalar polynomial p · q from vector polynomials p, q (k, 3)."""
    out: np.ndarray = np.zeros(1)
    for i in range(3):
        out = npoly.polyadd(out, npoly.polymul(p[:, i], q[:, i]))
    return out


def triple(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Scalar polynomial a · (b × c) from vector polynomials (k, 3)."""
    out: np.ndarray = np.zeros(1)
    for i in range(3):
        j, k = (i + 1) % 3, (i + 2) % 3
        cross_i: np.ndarray = npoly.polysub(
            npoly.polymul(b[:, j], c[:, k]), npoly.polymul(b[:, k], c[:, j])
        )
        out = npoly.polyadd(out, npoly.polymul(a[:, i], cross_i))
    return out


def candidates(p: np.ndarray, n_grid: int = 65) -> np.ndarray:
    """Parameters in [0, 1] that contain the maximiser of |p| for a scalar polynomial p.

    The ends, every real stationary point (roots of p' from the companion matrix, each then
    polished by Newton steps on p') and, as a guard against a root finder failure, a grid.
    Extra candidates can never overstate the maximum: each is a real point of [0, 1].
    """
    cand = [np.linspace(0.0, 1.0, n_grid)]
    dp = npoly.polyder(p) if len(p) > 1 else np.zeros(1)
    big = float(np.max(np.abs(dp)))
    if big > 0.0:
        # Drop leading coefficients at rounding level: they only add huge spurious roots and
        # worsen the companion matrix; the Newton polish below uses the full p'.
        keep = np.nonzero(np.abs(dp) > 1e-14 * big)[0]
        trimmed = dp[: keep[-1] + 1]
        if len(trimmed) > 1:
            x = np.clip(npoly.polyroots(trimmed).real, 0.0, 1.0)
            ddp = npoly.polyder(dp) if len(dp) > 1 else np.zeros(1)
            y = x.copy()
            with np.errstate(all="ignore"):
                for _ in range(4):
                    step = npoly.polyval(y, dp) / npoly.polyval(y, ddp)
                    y = np.where(np.isfinite(step), np.clip(y - step, 0.0, 1.0), y)
            cand += [x, y]
    return np.unique(np.concatenate(cand))


def weights(t: np.ndarray, order: int) -> np.ndarray:
    """(3, n) values of w_k^(order)(t), k = 1, 2, 3, in factored form.

    Factored, they keep full relative accuracy near t = 0 and t = 1, where the power form
    cancels (w_1 = t - 3t² + 3t³ - t⁴ has a triple root at 1): that keeps d ∥ E_k to
    rounding everywhere for a one-parameter pair.
    """
    s = 1.0 - t
    if order == 0:
        return np.stack([t * s**3, 1.5 * t**2 * s**2, t**3 * s])
    if order == 1:
        return np.stack(
            [s**2 * (1.0 - 4.0 * t), 3.0 * t * s * (1.0 - 2.0 * t), t**2 * (3.0 - 4.0 * t)]
        )
    return np.stack(
        [6.0 * s * (2.0 * t - 1.0), 3.0 * (1.0 - 6.0 * t + 6.0 * t**2), 6.0 * t * (1.0 - 2.0 * t)]
    )


def max_norm(c: np.ndarray) -> float:
    """max_{t ∈ [0,1]} ||Σ c_k t^k|| of a vector polynomial c (k, 3), via its stationary points."""
    t = candidates(vec_dot(c, c))
    return float(np.max(np.linalg.norm(horner(c, t), axis=1)))
