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


def op_lower_bound_rows(
    polygons: np.ndarray, index: np.ndarray, shapes: np.ndarray, weights, scale: np.ndarray
) -> np.ndarray:
    """(n,) :class:`OpBound`'s bound for row s of ``shapes`` (n, 3) on polygon
    ``polygons[index[s]]`` ((u, 4, 3)), for many polygons in one core call. The constants are
    taken row-wise, so they may differ from :meth:`OpBound.of` in the last bit; the 1e-6
    allowance covers that, and a bound only decides what is evaluated, never the result."""
    p = np.ascontiguousarray(polygons, dtype=np.float64)
    chord = np.sqrt(((p[:, 3] - p[:, 0]) ** 2).sum(axis=1))
    inner = np.sqrt(((p[:, 2] - p[:, 1]) ** 2).sum(axis=1))
    w = np.asarray(weights, dtype=float) * scale
    constant = w[2] * (chord + inner) + w[3] * chord
    jerk = _core.batch_jerk_energy_runs(
        p, np.ascontiguousarray(index, dtype=np.int64), np.ascontiguousarray(shapes), "any"
    )
    return (w[0] * jerk + constant[index]) * (1.0 - 1e-6)
