"""Shape parameters λ = (λ1, λ2, λ3): the boxes they live in and how sweeps sample them.

Three boxes matter (docs/design.md §1):

* :data:`PAPER_BOX` — λ1 ∈ (-2, 1), λ2 ∈ (-1, 2), λ3 ∈ (-1, 3), the paper's stated range and
  the default for sampling;
* :data:`NONNEGATIVE_BOX` — λ1 ∈ (-3, 1], λ2 ∈ [-2, 2], λ3 ∈ [-1, 3), where all four basis
  functions stay ≥ 0 and the curve keeps the convex-hull property (domain ``"nonnegative"``,
  the default for evaluation; λ1 = -3 and λ3 = 3 are left out because the end speed vanishes
  there and curvature is unbounded);
* any finite λ (domain ``"any"``), which the paper's own tables need (e.g. λ2 = -1.4879).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import as_array, finite
from ..errors import ArrayShapeError, OpahError

DOMAINS = ("nonnegative", "paper", "any")

# The largest |λ| the core accepts (its MAX_ABS_SHAPE): beyond it the curve's coefficients
# and metrics would overflow float64.
MAX_ABS_SHAPE = 1e20


@dataclass(frozen=True)
class ShapeBox:
    """An axis-aligned box of shape parameters: ``low[k] ≤ λ_{k+1} ≤ high[k]``."""

    low: tuple[float, float, float]
    high: tuple[float, float, float]

    def __post_init__(self):
        lo = finite(as_array(self.low, "shape_box.low"), "shape_box.low")
        hi = finite(as_array(self.high, "shape_box.high"), "shape_box.high")
        if lo.shape != (3,) or hi.shape != (3,):
            raise ArrayShapeError("shape_box: low and high must each have 3 entries")
        big = np.abs(np.concatenate([lo, hi])) > MAX_ABS_SHAPE
        if big.any():
            v = np.concatenate([lo, hi])[np.argmax(big)]
            raise OpahError(
                f"shape_box: {v:g} exceeds {MAX_ABS_SHAPE:g} in magnitude: the curves' "
                "coefficients and metrics would overflow float64"
            )
        if np.any(hi <= lo):
            raise OpahError(f"shape_box: every high must exceed its low, got {lo} and {hi}")
        object.__setattr__(self, "low", tuple(float(v) for v in lo))
        object.__setattr__(self, "high", tuple(float(v) for v in hi))

    @classmethod
    def coerce(cls, value) -> ShapeBox:
        """A ShapeBox from a ShapeBox, ``[[l1, l2, l3], [h1, h2, h3]]`` or a (3, 2) table."""
        if isinstance(value, ShapeBox):
            return value
        arr = as_array(value, "shape_box")
        if arr.shape == (2, 3):
            return cls(tuple(arr[0]), tuple(arr[1]))
        if arr.shape == (3, 2):
            return cls(tuple(arr[:, 0]), tuple(arr[:, 1]))
        raise ArrayShapeError(
            "shape_box: expected [[low1, low2, low3], [high1, high2, high3]], "
            f"got shape {arr.shape}"
        )

    def as_list(self) -> list[list[float]]:
        return [list(self.low), list(self.high)]

    def sample(self, n: int, rng: np.random.Generator, method: str = "uniform") -> np.ndarray:
        """``n`` shape parameters in the box, shape (n, 3).

        ``method="uniform"`` draws i.i.d. uniform samples from ``rng``; ``"sobol"`` takes a
        scrambled Sobol sequence seeded from ``rng`` (low discrepancy, better coverage for the
        same n). Both depend only on the generator's state, never on the thread count.
        """
        if n < 0:
            raise OpahError(f"samples: must be ≥ 0, got {n}")
        if method == "uniform":
            u = rng.random((n, 3))
        elif method == "sobol":
            # Lazy: scipy.stats adds about 2 s to `import opah`; only these methods need it.
            from scipy.stats import qmc

            u = qmc.Sobol(3, scramble=True, seed=rng).random(n)
        else:
            raise OpahError(f'sampling: unknown method {method!r}; expected "uniform" or "sobol"')
        return self.from_unit(u)

    def from_unit(self, u: np.ndarray) -> np.ndarray:
        """(n, 3) points of the box from (n, 3) variates in [0, 1): low + u · (high − low),
        clipped one ulp inside (the box may be open)."""
        lo, hi = np.asarray(self.low), np.asarray(self.high)
        s = lo + u * (hi - lo)
        return np.clip(s, np.nextafter(lo, hi), np.nextafter(hi, lo))


PAPER_BOX = ShapeBox((-2.0, -1.0, -1.0), (1.0, 2.0, 3.0))
NONNEGATIVE_BOX = ShapeBox((-3.0, -2.0, -1.0), (1.0, 2.0, 3.0))


def sample_shapes(
    n: int, box=PAPER_BOX, seed: int | None = 0, method: str = "uniform"
) -> np.ndarray:
    """``n`` shape parameters drawn from ``box`` with ``seed``, shape (n, 3), float64.

    The same seed gives the same samples on every machine and thread count.

    Args:
        n: how many, an integer ≥ 0 (at most 10⁹: an (n, 3) float64 array).
        seed: None (fresh entropy), an integer ≥ 0, a ``numpy.random.SeedSequence`` or a
            ``numpy.random.Generator``.
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 0 <= n <= 10**9:
        raise OpahError(f"n: expected an integer in [0, 1e9], got {n!r}")
    if seed is not None and not isinstance(seed, (np.random.SeedSequence, np.random.Generator)):
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise OpahError(f"seed: expected None or an integer ≥ 0, got {seed!r}")
    return ShapeBox.coerce(box).sample(int(n), np.random.default_rng(seed), method)
