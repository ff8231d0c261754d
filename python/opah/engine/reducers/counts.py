"""Counts per polygon: curves drawn, valid curves, valid pairs (both curves valid).

A block's partial is sparse, the counts of the polygons it holds only, so a sweep over 10⁵
polygons neither allocates nor adds 10⁵-long arrays per block; the result is dense.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .base import Reducer

_FIELDS = ("curves", "valid_curves", "valid_pairs")


@dataclass
class Counts:
    """(m,) int64 arrays, one entry per polygon."""

    curves: np.ndarray
    valid_curves: np.ndarray
    valid_pairs: np.ndarray

    def __eq__(self, other) -> bool:
        if not isinstance(other, Counts):
            return NotImplemented
        return all(np.array_equal(getattr(self, k), getattr(other, k)) for k in _FIELDS)


def _sum_by(inv: np.ndarray, values: np.ndarray, n: int) -> np.ndarray:
    """(n,) int64: the sum of ``values`` at each index of ``inv``."""
    out = np.zeros(n, np.int64)
    np.add.at(out, inv, np.asarray(values, np.int64))
    return out


@dataclass
class SparseCounts:
    """A partial: ``polygons`` (sorted, distinct int64) and their counts, (3, len) int64 in
    the order curves, valid curves, valid pairs. ``polygons`` None: dense, every polygon
    0 … size − 1 (a merge goes dense once it holds an eighth of them: adding a block to a dense
    total is then one scatter, not a sorted union)."""

    polygons: np.ndarray | None = field(default_factory=lambda: np.zeros(0, np.int64))
    counts: np.ndarray = field(default_factory=lambda: np.zeros((3, 0), np.int64))
    size: int = 0

    @classmethod
    def of(cls, polygons: np.ndarray, counts: np.ndarray, size: int) -> SparseCounts:
        """Sums the columns of ``counts`` (3, n) that share a polygon."""
        polygons = np.asarray(polygons, np.int64)
        order = np.argsort(polygons, kind="stable")
        ids = polygons[order]
        if len(ids) < 2 or (ids[1:] > ids[:-1]).all():  # distinct (a batch): nothing to sum
            return cls(ids, np.asarray(counts, np.int64)[:, order], size)
        ids, inv = np.unique(polygons, return_inverse=True)
        out = np.zeros((3, len(ids)), np.int64)
        for i in range(3):
            out[i] = _sum_by(inv, counts[i], len(ids))
        return cls(ids, out, size)

    def __len__(self) -> int:
        return self.counts.shape[1]

    def dense(self) -> np.ndarray:
        """(3, size) the counts of every polygon."""
        if self.polygons is None:
            return self.counts
        out = np.zeros((3, self.size), np.int64)
        out[:, self.polygons] = self.counts
        return out

    @property
    def curves(self) -> np.ndarray:
        """(size,) as :attr:`Counts.curves`."""
        return self.dense()[0]

    @property
    def valid_curves(self) -> np.ndarray:
        return self.dense()[1]

    @property
    def valid_pairs(self) -> np.ndarray:
        return self.dense()[2]

    def __eq__(self, other) -> bool:
        if not isinstance(other, SparseCounts):
            return NotImplemented
        return self.size == other.size and np.array_equal(self.dense(), other.dense())


class ValidCounts(Reducer):
    name = "counts"

    def empty(self, spec) -> SparseCounts:
        return SparseCounts(size=spec.n_polygons)

    def block(self, data) -> SparseCounts:
        seg = data.segments
        valid = data.valid
        vc = np.add.reduceat(valid.sum(axis=0), seg[:-1])
        vp = np.add.reduceat(valid[0] & valid[1], seg[:-1])
        counts = np.stack([2 * np.diff(seg), vc, vp]).astype(np.int64)
        polygons = np.array([k for k, _ in data.pairs], np.int64)
        return SparseCounts.of(polygons, counts, data.spec.n_polygons)

    def merge(self, a: SparseCounts, b: SparseCounts) -> SparseCounts:
        if not len(a):
            return b
        if not len(b):
            return a
        if a.polygons is None or b.polygons is None:
            big, small = (a, b) if a.polygons is None else (b, a)
            out = big.counts.copy()
            if small.polygons is None:
                out += small.counts
            else:
                out[:, small.polygons] += small.counts  # distinct polygons
            return SparseCounts(None, out, big.size)
        ids = np.union1d(a.polygons, b.polygons)
        if 8 * len(ids) >= a.size:
            return self.merge(SparseCounts(None, a.dense(), a.size), b)
        out = np.zeros((3, len(ids)), np.int64)
        out[:, np.searchsorted(ids, a.polygons)] += a.counts  # distinct within each partial
        out[:, np.searchsorted(ids, b.polygons)] += b.counts
        return SparseCounts(ids, out, a.size)

    def result(self, spec, partial: SparseCounts) -> Counts:
        return Counts(*partial.dense())
