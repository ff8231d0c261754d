"""A certified lower bound of OP (Eq. 7) per curve, cheap enough to screen before metrics.

O_J is exact (the quadratic form [1, λ] M [1, λ] of the polygon's jerk matrix); O_κ ≥ 0;
L ≥ ||P3 − P0||; and by the triangle inequality Σ_i ||r − P_i|| ≥ ||P3 − P0|| + ||P2 − P1||
pointwise, so O_d is at least that. A relative 1e-6 is taken off to cover rounding and
quadrature error.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..curve import Curve


def op_scale(chord: float, normalize: str) -> np.ndarray:
    """(4,) the factors that make (O_J, O_κ, O_d, O_L) dimensionless (see opah.objectives)."""
    D = chord
    return np.array([D**-2, D**2, 1.0 / D, 1.0 / D]) if normalize == "chord" else np.ones(4)


@dataclass(frozen=True)
class OpBound:
    """The bound's constants for one polygon: jerk matrix (4, 4) and the constant part."""

    jerk: np.ndarray
    constant: float
    jerk_weight: float

    @classmethod
    def of(cls, p: np.ndarray, weights, scale: np.ndarray) -> OpBound:
        M = Curve(p, (0.0, 0.0, 0.0)).jerk_matrix()
        chord = float(np.linalg.norm(p[3] - p[0]))
        inner = float(np.linalg.norm(p[2] - p[1]))
        w = np.asarray(weights, dtype=float) * scale
        return cls(M, float(w[2] * (chord + inner) + w[3] * chord), float(w[0]))

    def __call__(self, shapes: np.ndarray) -> np.ndarray:
        """(n,) the bound for λ rows ``shapes`` (n, 3)."""
        M = self.jerk
        # The quadratic form column by column: numpy is several times slower on rows of 4.
        l1, l2, l3 = shapes[:, 0], shapes[:, 1], shapes[:, 2]
        jerk = (M[0, 1] + M[1, 0]) * l1
        jerk += (M[0, 2] + M[2, 0]) * l2
        jerk += (M[0, 3] + M[3, 0]) * l3
        jerk += (M[1, 1] * l1 + (M[1, 2] + M[2, 1]) * l2 + (M[1, 3] + M[3, 1]) * l3) * l1
        jerk += (M[2, 2] * l2 + (M[2, 3] + M[3, 2]) * l3) * l2
        jerk += M[3, 3] * l3 * l3
        jerk += M[0, 0]
        return (self.jerk_weight * jerk + self.constant) * (1.0 - 1e-6)


def op_lower_bound(p: np.ndarray, shapes: np.ndarray, weights, scale: np.ndarray) -> np.ndarray:
    """(n,) a certified lower bound of OP for curves on polygon ``p`` (4, 3)."""
    return OpBound.of(p, weights, scale)(shapes)
