"""A mergeable log-bucket histogram with edges fixed before any data (for quantiles).

Bucket edges are 2^e · (1 + j/SUB) for integers e and j = 0 … SUB − 1: every octave is cut
into :data:`SUB` equal parts, so a bucket spans a relative width of at most 1/SUB and a
quantile read from the buckets is within 1/(2·SUB) (relative) of the true order statistic.
The bucket of x > 0 is found exactly from its binary exponent and mantissa (``frexp``), so it
is the same on every machine. Counts are integers: merging is exact and order-independent.
Zeros are counted apart; the metrics summarised are ≥ 0.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

SUB = 128


def bucket_ids(x: np.ndarray) -> np.ndarray:
    """(n,) int64 bucket ids of positive finite values."""
    m, e = np.frexp(x)  # x = m · 2^e, m ∈ [0.5, 1)
    j = np.floor((2.0 * m - 1.0) * SUB).astype(np.int64)  # exact: 2m − 1 ∈ [0, 1)
    return e.astype(np.int64) * SUB + np.minimum(j, SUB - 1)


def bucket_edges(ids: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) edges of buckets ``ids``."""
    e, j = np.divmod(np.asarray(ids, dtype=np.int64), SUB)
    lo = np.ldexp(0.5 * (1.0 + j / SUB), e.astype(np.int32))
    hi = np.ldexp(0.5 * (1.0 + (j + 1) / SUB), e.astype(np.int32))
    return lo, hi


@dataclass
class LogHistogram:
    """Counts per bucket: ``ids`` (sorted int64) and ``counts`` (int64), plus zeros and
    negatives (counted, not bucketed)."""

    ids: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    counts: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    zeros: int = 0
    negatives: int = 0

    @classmethod
    def of(cls, x: np.ndarray) -> LogHistogram:
        """The histogram of finite values ``x``."""
        x = np.asarray(x, dtype=np.float64)
        pos = x[x > 0]
        ids, counts = np.unique(bucket_ids(pos), return_counts=True)
        return cls(
            ids.astype(np.int64),
            counts.astype(np.int64),
            int(np.count_nonzero(x == 0)),
            int(np.count_nonzero(x < 0)),
        )

    def merge(self, other: LogHistogram) -> LogHistogram:
        zeros, negatives = self.zeros + other.zeros, self.negatives + other.negatives
        a, b = self, other
        if not len(a.ids) or not len(b.ids):
            one = b if not len(a.ids) else a
            return LogHistogram(one.ids.copy(), one.counts.copy(), zeros, negatives)
        lo, hi = int(min(a.ids[0], b.ids[0])), int(max(a.ids[-1], b.ids[-1]))
        if hi - lo < 4 * (len(a.ids) + len(b.ids)) + 4096:
            # A dense count over the span (a metric spans a few octaves): each side's ids are
            # distinct, and every stored count is > 0, so the nonzero buckets are the union.
            dense = np.zeros(hi - lo + 1, np.int64)
            dense[a.ids - lo] += a.counts
            dense[b.ids - lo] += b.counts
            nz = np.flatnonzero(dense)
            return LogHistogram(nz + lo, dense[nz], zeros, negatives)
        ids, inv = np.unique(np.concatenate([a.ids, b.ids]), return_inverse=True)
        counts = np.zeros(len(ids), np.int64)
        np.add.at(counts, inv, np.concatenate([a.counts, b.counts]))
        return LogHistogram(ids, counts, zeros, negatives)

    @property
    def total(self) -> int:
        return int(self.counts.sum()) + self.zeros + self.negatives

    def quantile(self, q: float) -> float:
        """The q-quantile (0 ≤ q ≤ 1) as the geometric middle of its bucket (nan if empty).

        Negative values (none for the sweep's metrics) are not resolved: they count as −0.
        """
        n = self.total
        if n == 0:
            return float("nan")
        rank = min(int(np.floor(q * (n - 1))), n - 1)  # the lower order statistic
        low = self.negatives + self.zeros
        if rank < self.negatives:
            return -0.0
        if rank < low:
            return 0.0
        i = int(np.searchsorted(np.cumsum(self.counts), rank - low, side="right"))
        lo, hi = bucket_edges(self.ids[i : i + 1])
        return float(np.sqrt(lo[0]) * np.sqrt(hi[0]))  # no overflow near the float limit

    def __eq__(self, other) -> bool:
        if not isinstance(other, LogHistogram):
            return NotImplemented
        return (
            np.array_equal(self.ids, other.ids)
            and np.array_equal(self.counts, other.counts)
            and (self.zeros, self.negatives) == (other.zeros, other.negatives)
        )
