"""A certified lower bound of OP (Eq. 7) per curve, cheap enough to screen before metrics.

O_J is exact (the core's closed-form jerk energy, the same bits as the metrics' own); O_κ ≥ 0;
L ≥ ||P3 − P0||; and by the triangle inequality Σ_i ||r − P_i|| ≥ ||P3 − P0|| + ||P2 − P1||
pointwise, so O_d is at least that. A relative 1e-6 is taken off to cover rounding and
quadrature error. A weighted term beyond the paper's four counts as 0, which holds for the
terms that are ≥ 0 (:attr:`opah.objectives.Term.nonnegative`); with another, there is no bound.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _core
from ..objectives import TERMS, Objective


@dataclass(frozen=True)
class OpBound:
    """The bound's constants for one polygon: its control points (4, 3) and the constant part."""

    control_points: np.ndarray
    constant: float
    jerk_weight: float

    @classmethod
    def for_objective(cls, p: np.ndarray, objective: Objective) -> OpBound | None:
        """The bound of ``objective`` on polygon ``p``; None when it has none (a weighted
        term that may be negative)."""
        if not objective.bounded_by_paper_terms:
            return None
        return cls.of(p, *objective.part(TERMS))

    @classmethod
    def of(cls, p: np.ndarray, weights, scale: np.ndarray) -> OpBound:
        """``weights`` and ``scale``: (4,) those of the paper's terms (jerk, curvature,
        distance, length)."""
        p = np.ascontiguousarray(p, dtype=np.float64)
        chord = float(np.linalg.norm(p[3] - p[0]))
        inner = float(np.linalg.norm(p[2] - p[1]))
        w = np.asarray(weights, dtype=float) * scale
        return cls(p, float(w[2] * (chord + inner) + w[3] * chord), float(w[0]))

    def __call__(self, shapes: np.ndarray) -> np.ndarray:
        """(n,) the bound for λ rows ``shapes`` (n, 3)."""
        # In the core: numpy's quadratic form, column by column, was 14 % of a plan's sweep.
        jerk = _core.batch_jerk_energy(self.control_points, np.ascontiguousarray(shapes), "any")
        return (self.jerk_weight * jerk + self.constant) * (1.0 - 1e-6)


def op_lower_bound(p: np.ndarray, shapes: np.ndarray, weights, scale: np.ndarray) -> np.ndarray:
    """(n,) a certified lower bound of OP for curves on polygon ``p`` (4, 3)."""
    return OpBound.of(p, weights, scale)(shapes)
