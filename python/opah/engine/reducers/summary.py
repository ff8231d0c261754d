"""Per-polygon summaries of the metrics of every valid curve (both members of each pair).

For length, O_J (jerk_energy), O_κ (curvature_energy), O_d (distance_objective),
∫κ du (mean_curvature), ∫|τ| du (mean_abs_torsion) and OP: count, min, max, the mean (an
exact sum, :mod:`opah.engine.exact`) and a log-bucket histogram for quantiles
(:mod:`opah.engine.histogram`). Everything merges exactly, so the summary is bitwise the same
whatever the order of the blocks. Needs metrics of every valid curve: no pruning.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

from ... import _core
from ...curve.bezier import METRICS
from .. import exact
from ..histogram import LogHistogram
from .base import Reducer

SUMMARY_METRICS = (*METRICS, "op")


@dataclass
class MetricStats:
    """Summary of one metric over a set of curves. ``nonfinite`` values are left out."""

    count: int = 0
    minimum: float = math.inf
    maximum: float = -math.inf
    sum: list = field(default_factory=list)
    histogram: LogHistogram = field(default_factory=LogHistogram)
    nonfinite: int = 0

    @classmethod
    def of(cls, x: np.ndarray) -> MetricStats:
        ok = np.isfinite(x)
        v = x[ok]
        if len(v) == 0:
            return cls(nonfinite=int((~ok).sum()))
        return cls(
            len(v),
            float(v.min()),
            float(v.max()),
            [math.fsum(v.tolist())],
            LogHistogram.of(v),
            int((~ok).sum()),
        )

    @classmethod
    def of_segments(cls, values: np.ndarray, offsets: np.ndarray) -> list[list[MetricStats]]:
        """``out[j][c]``: the summary of row c of ``values`` (C, n) over its columns
        ``offsets[j] … offsets[j + 1] − 1``; each the same as :meth:`of` of that slice (the
        core computes them, in parallel)."""
        values = np.ascontiguousarray(values, dtype=np.float64)
        d = _core.segment_stats(values, np.ascontiguousarray(offsets, dtype=np.int64))
        return cls.of_core(d, lambda j, c: values[c, offsets[j] : offsets[j + 1]])

    @classmethod
    def of_core(
        cls, d: Mapping, values: Callable[[int, int], np.ndarray]
    ) -> list[list[MetricStats]]:
        """The summaries of ``opah._core.segment_stats``' output ``d``; ``values(j, c)`` gives
        row c of segment j, read only when the core's sum overflowed."""
        segments, rows = d["count"].shape
        ho, hid, hc = d["hist_offsets"], d["hist_ids"], d["hist_counts"]
        out = []
        for j in range(segments):
            row = []
            for c in range(rows):
                count, nonfinite = int(d["count"][j, c]), int(d["nonfinite"][j, c])
                if count == 0:
                    row.append(cls(nonfinite=nonfinite))
                    continue
                total = float(d["sum"][j, c])
                if math.isnan(total):  # an intermediate overflow: math.fsum says so
                    v = values(j, c)
                    total = math.fsum(v[np.isfinite(v)].tolist())
                h0, h1 = ho[j * rows + c], ho[j * rows + c + 1]
                hist = LogHistogram(
                    hid[h0:h1].copy(),
                    hc[h0:h1].copy(),
                    int(d["zeros"][j, c]),
                    int(d["negatives"][j, c]),
                )
                row.append(
                    cls(
                        count,
                        float(d["min"][j, c]),
                        float(d["max"][j, c]),
                        [total],
                        hist,
                        nonfinite,
                    )
                )
            out.append(row)
        return out

    def merge(self, o: MetricStats) -> MetricStats:
        return MetricStats(
            self.count + o.count,
            min(self.minimum, o.minimum),
            max(self.maximum, o.maximum),
            exact.merge(self.sum, o.sum),
            self.histogram.merge(o.histogram),
            self.nonfinite + o.nonfinite,
        )

    @property
    def mean(self) -> float:
        return exact.value(self.sum) / self.count if self.count else math.nan

    def quantile(self, q: float) -> float:
        """Within 1/256 (relative) of the true quantile, clipped to [min, max]."""
        v = self.histogram.quantile(q)
        return v if math.isnan(v) else min(max(v, self.minimum), self.maximum)

    def as_dict(self) -> dict:
        return {
            "count": self.count,
            "min": self.minimum if self.count else math.nan,
            "max": self.maximum if self.count else math.nan,
            "mean": self.mean,
            "p05": self.quantile(0.05),
            "median": self.quantile(0.5),
            "p95": self.quantile(0.95),
        }

    def __eq__(self, o) -> bool:
        if not isinstance(o, MetricStats):
            return NotImplemented
        return (
            (self.count, self.minimum, self.maximum, self.nonfinite)
            == (o.count, o.minimum, o.maximum, o.nonfinite)
            and exact.value(self.sum) == exact.value(o.sum)
            and self.histogram == o.histogram
        )


def _merge_maps(a: dict, b: dict) -> dict:
    out = dict(a)
    for k, v in b.items():
        out[k] = out[k].merge(v) if k in out else v
    return out


class MetricSummary(Reducer):
    """{polygon: {metric: MetricStats}} over valid curves."""

    name = "summary"
    needs_every_valid_curve = True

    def empty(self, spec) -> dict:
        return {}

    def block(self, data) -> dict:
        # Per (polygon, block) of the data, its valid curves: side 0's, then side 1's (the
        # order of the exact per-block sums is part of the result's definition).
        cols = [data.columns.index(n) for n in METRICS]
        if self.name in data.core:  # the block's one core call summarised its valid curves

            def column(j: int, c: int) -> np.ndarray:  # only on an overflowed sum
                tables = [data.valid_metrics(side) for side in (0, 1)]
                if c == len(cols):
                    return np.concatenate([op for _, _, op in tables])
                return np.concatenate([v[:, cols[c]] for _, v, _ in tables])

            ((k, _),) = data.pairs
            (one,) = MetricStats.of_core(data.core[self.name], column)
            return {k: dict(zip(SUMMARY_METRICS, one, strict=True))}
        tables = [data.valid_metrics(side) for side in (0, 1)]
        values = np.concatenate(
            [np.concatenate([v[:, cols].T, op[None]]) for _, v, op in tables], axis=1
        )
        segments = len(data.pairs)
        if segments == 1:
            offsets = np.array([0, values.shape[1]])
        else:
            # Segment-major; within a segment side 0's rows come first (stable sort).
            seg = np.concatenate(
                [np.searchsorted(data.segments, rows, side="right") - 1 for rows, _, _ in tables]
            )
            values = values[:, np.argsort(seg, kind="stable")]
            offsets = np.concatenate([[0], np.cumsum(np.bincount(seg, minlength=segments))])
        stats = MetricStats.of_segments(values, offsets)
        out: dict = {}
        for (k, _), st in zip(data.pairs, stats, strict=True):
            part = dict(zip(SUMMARY_METRICS, st, strict=True))
            out[k] = _merge_maps(out[k], part) if k in out else part
        return out

    def merge(self, a: dict, b: dict) -> dict:
        if len(a) < len(b):  # copy the smaller: merging into a sweep's total stays O(block)
            a, b = b, a
        out = dict(a)
        for k, v in b.items():
            out[k] = _merge_maps(out[k], v) if k in out else v
        return out

    def result(self, spec, partial: dict) -> dict:
        """{polygon index or "all": {metric: MetricStats}}, every polygon present."""
        empty = {n: MetricStats() for n in SUMMARY_METRICS}
        out: dict = {k: partial.get(k, empty) for k in range(spec.n_polygons)}
        total = dict(empty)
        for k in range(spec.n_polygons):
            total = _merge_maps(total, out[k])
        out["all"] = total
        return out
