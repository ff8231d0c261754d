"""The exact Pareto front of the valid curves on (O_J, O_κ, O_d, O_L), the non-dominated set
(``pareto="exact"``; the default is the bounded ε-dominance archive of
:mod:`opah.engine.reducers.epsilon`).

Every valid curve, both members of each pair, on the raw metrics (jerk_energy,
curvature_energy, distance_objective, length); dominance does not change under the chord
normalisation's positive per-objective scales. Needs every valid curve: no pruning.

Size and cost: four objectives of three parameters λ make a 3-D surface in objective space,
and its non-dominated part is 3-D too, so a fixed fraction of the samples stays on the
front as the sweep grows (measured on the paper's Example 1: 9,065 of 2×10^5 curves, still
growing linearly). The front is therefore O(samples) in memory and merging costs
O(block × front); it is meant for sweeps up to about 10^5 curves.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ...objectives import PAPER_TERMS
from ..pareto import dominated_by_any, elite, merge_fronts, nondominated
from .base import Reducer

#: The metric columns of the paper's four objective terms (O_J, O_κ, O_d, O_L), in order.
OBJECTIVES = tuple(t.metric for t in PAPER_TERMS)


@dataclass
class Front:
    """Non-dominated curves sorted by (polygon, sample, side); side 0 is r(λ), 1 r(λ*).

    Attributes: polygon, sample, side (n,) int64; objectives (n, 4) in the order of
    :data:`OBJECTIVES`; shape (n, 3) the curve's λ; widths: for an ε-dominance archive
    (:class:`~opah.engine.reducers.epsilon.EpsilonFront`) the box widths ε (4,) in the
    objectives' units, None for the exact front.
    """

    polygon: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    sample: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    side: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    objectives: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))
    shape: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    widths: np.ndarray | None = None

    _FIELDS = ("polygon", "sample", "side", "objectives", "shape")

    def __len__(self) -> int:
        return len(self.polygon)

    def take(self, idx) -> Front:
        return Front(*(getattr(self, k)[idx] for k in self._FIELDS))

    @staticmethod
    def concat(a: Front, b: Front) -> Front:
        return Front(*(np.concatenate([getattr(a, k), getattr(b, k)]) for k in Front._FIELDS))

    def canonical(self) -> Front:
        return self.take(np.lexsort((self.side, self.sample, self.polygon)))

    def reduced(self) -> Front:
        """The non-dominated rows, in canonical order."""
        return self.take(nondominated(self.objectives)).canonical()

    @property
    def exact(self) -> bool:
        """True for the exact front, False for an ε-dominance archive."""
        return self.widths is None

    def __eq__(self, other) -> bool:
        if not isinstance(other, Front):
            return NotImplemented
        return all(
            np.array_equal(getattr(self, k), getattr(other, k)) for k in self._FIELDS
        ) and np.array_equal(
            np.asarray(self.widths if self.widths is not None else []),
            np.asarray(other.widths if other.widths is not None else []),
        )


class ParetoFront(Reducer):
    """Blocks are culled first against a hint, up to ``hint_size`` points of the front found
    so far (sent with each task, like the best-K threshold): a curve that a known valid curve
    dominates is not on the front, so the result is unchanged and the work much smaller."""

    name = "pareto"
    needs_every_valid_curve = True

    def __init__(self, hint_size: int = 256):
        self.hint_size = int(hint_size)

    def hint(self, partial: Front, previous=None) -> np.ndarray:
        f = partial.objectives
        if previous is not None and len(previous):
            f = np.concatenate([previous, f])
        return elite(f, self.hint_size)

    def tighter(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return elite(np.concatenate([a, b]), self.hint_size)

    def empty(self, spec) -> Front:
        return Front()

    def block(self, data) -> Front:
        parts = []
        for side in (0, 1):
            rows = data.valid_rows(side)
            met = data.metrics(side, rows)
            obj = np.stack([met[n] for n in OBJECTIVES], axis=1)
            ok = np.isfinite(obj).all(axis=1)
            hint = data.hints.get(self.name)
            if hint is not None:
                ok &= ~dominated_by_any(hint, obj)
            rows, obj = rows[ok], obj[ok]
            parts.append(
                Front(
                    data.row_polygon[rows],
                    data.samples[rows],
                    np.full(len(rows), side, np.int64),
                    obj,
                    data.shapes[side, rows],
                )
            )
        return Front.concat(*parts).reduced()

    def merge(self, a: Front, b: Front) -> Front:
        ia, ib = merge_fronts(a.objectives, b.objectives)
        return Front.concat(a.take(ia), b.take(ib)).canonical()
