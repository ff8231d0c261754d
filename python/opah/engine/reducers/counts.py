"""Counts per polygon: curves drawn, valid curves, valid pairs (both curves valid)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import Reducer


@dataclass
class Counts:
    """(m,) int64 arrays, one entry per polygon."""

    curves: np.ndarray
    valid_curves: np.ndarray
    valid_pairs: np.ndarray

    def __eq__(self, other) -> bool:
        if not isinstance(other, Counts):
            return NotImplemented
        return all(
            np.array_equal(getattr(self, k), getattr(other, k))
            for k in ("curves", "valid_curves", "valid_pairs")
        )


class ValidCounts(Reducer):
    name = "counts"

    def empty(self, spec) -> Counts:
        m = spec.n_polygons
        return Counts(*(np.zeros(m, np.int64) for _ in range(3)))

    def block(self, data) -> Counts:
        out = self.empty(data.spec)
        k = data.polygon
        out.curves[k] = 2 * data.n
        out.valid_curves[k] = int(data.valid.sum())
        out.valid_pairs[k] = int((data.valid[0] & data.valid[1]).sum())
        return out

    def merge(self, a: Counts, b: Counts) -> Counts:
        return Counts(
            a.curves + b.curves, a.valid_curves + b.valid_curves, a.valid_pairs + b.valid_pairs
        )
