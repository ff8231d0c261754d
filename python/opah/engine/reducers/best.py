"""The best K valid pairs by OP_sum, ties broken by (polygon, sample index).

Pruning (the planner's "rank" stage): a pair's OP_sum is bounded below, certified, by
:mod:`opah.engine.bound`. The threshold T is the K-th best OP_sum among pairs already
evaluated (anywhere, in any block); a pair with bound > T has K pairs strictly better, so it
cannot be in the final best K and its metrics are never computed. Within a block, pairs are
evaluated in order of their bound, and T tightens as they are. The result is therefore the
best K of evaluating every pair, whatever T was when a block ran; only the work differs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ...curve.bezier import METRICS
from .base import Reducer


@dataclass
class PairTable:
    """Pairs sorted by (OP_sum, polygon, sample).

    Attributes:
        polygon, sample: (n,) int64.
        shape: (n, 2, 3) λ and λ*.
        metrics: (n, 2, C) the metrics of r(λ) and r(λ*), columns as the blocks' (the
            first six as :data:`opah.METRICS`).
        op: (n, 2) OP of each curve.
        evaluated: pairs whose metrics were computed to find these (work, not result: it
            depends on when thresholds arrived, so it is excluded from equality).
    """

    polygon: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    sample: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    shape: np.ndarray = field(default_factory=lambda: np.zeros((0, 2, 3)))
    metrics: np.ndarray = field(default_factory=lambda: np.zeros((0, 2, len(METRICS))))
    op: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    evaluated: int = 0

    def __len__(self) -> int:
        return len(self.polygon)

    @property
    def op_sum(self) -> np.ndarray:
        return self.op[:, 0] + self.op[:, 1]

    def metric(self, name: str, side: int) -> np.ndarray:
        return self.metrics[:, side, METRICS.index(name)]

    def take(self, idx) -> PairTable:
        return PairTable(
            self.polygon[idx],
            self.sample[idx],
            self.shape[idx],
            self.metrics[idx],
            self.op[idx],
            self.evaluated,
        )

    def top(self, k: int) -> PairTable:
        """The best k rows, in the canonical order."""
        order = np.lexsort((self.sample, self.polygon, self.op_sum))[:k]
        return self.take(order)

    @staticmethod
    def concat(a: PairTable, b: PairTable) -> PairTable:
        # An empty table may have other metric columns than a block's (the smoothness terms).
        if not len(a) or not len(b):
            out = (b if not len(a) else a).take(np.arange(max(len(a), len(b))))
            out.evaluated = a.evaluated + b.evaluated
            return out
        return PairTable(
            np.concatenate([a.polygon, b.polygon]),
            np.concatenate([a.sample, b.sample]),
            np.concatenate([a.shape, b.shape]),
            np.concatenate([a.metrics, b.metrics]),
            np.concatenate([a.op, b.op]),
            a.evaluated + b.evaluated,
        )

    def __eq__(self, other) -> bool:
        if not isinstance(other, PairTable):
            return NotImplemented
        return all(
            np.array_equal(getattr(self, k), getattr(other, k))
            for k in ("polygon", "sample", "shape", "metrics", "op")
        )


class BestPairs(Reducer):
    """Keeps the best ``k`` valid pairs by OP_sum (K ≥ 1)."""

    name = "best"

    def __init__(self, k: int = 1000, chunk: int = 512):
        self.k = int(k)
        self.chunk = int(chunk)

    def __repr__(self) -> str:
        return f"BestPairs(k={self.k})"

    def empty(self, spec) -> PairTable:
        return PairTable()

    def threshold(self, partial: PairTable) -> float:
        """The K-th best OP_sum of a partial (+inf with fewer than K pairs)."""
        if len(partial) < self.k:
            return math.inf
        return float(partial.op_sum[self.k - 1])

    def hint(self, partial: PairTable, previous=None) -> float:
        t = self.threshold(partial)
        return t if previous is None else min(t, previous)

    def tighter(self, a: float, b: float) -> float:
        return min(a, b)

    def polygon_order(self, spec) -> list[int]:
        """Polygons by the OP of the curve at the λ box's centre, best first: the threshold
        then comes from a good polygon's pairs early, and the other polygons' blocks evaluate
        only the pairs whose bound is below it."""
        box = spec.stream.box
        centre = (np.asarray(box.low, float) + np.asarray(box.high, float)) / 2
        m = spec.n_polygons
        # Every polygon's centre curve in one core call: the same values as one call each.
        op = spec.op(spec.evaluate_rows(np.arange(m), np.tile(centre, (m, 1)), metrics=True))
        return np.lexsort((np.arange(m), op)).tolist()

    def _evaluate(self, data, rows: np.ndarray) -> PairTable:
        metrics = data.pair_metric_array(rows)
        if data.op_rows is not None and data.have[:, rows].all():
            op = data.op_rows[:, rows].T  # the one core call's OP: the same bits
        else:
            op = np.stack(
                [
                    data.spec.op({n: metrics[:, side, j] for j, n in enumerate(data.columns)})
                    for side in (0, 1)
                ],
                axis=1,
            )
        return PairTable(
            data.row_polygon[rows],
            data.samples[rows],
            data.shapes[:, rows].transpose(1, 0, 2).copy(),
            metrics,
            op,
            len(rows),
        )

    def _candidates(self, data, rows: np.ndarray) -> np.ndarray:
        """The pairs ``rows`` whose OP_sum is at most the K-th least (ties kept), from the OP
        the block already holds for every valid curve, when it does: the pair table is then
        built for about K pairs, not the whole block. The top K of them is the top K of
        ``rows`` (OP is elementwise: these are the bits :meth:`_evaluate` computes)."""
        if len(rows) <= self.k:
            return rows
        if data.op_rows is not None:
            op_sum = data.op_rows[0, rows] + data.op_rows[1, rows]
        else:
            (v0, _, op0), (v1, _, op1) = (data.valid_metrics(side) for side in (0, 1))
            op_sum = op0[np.searchsorted(v0, rows)] + op1[np.searchsorted(v1, rows)]
        kth = np.partition(op_sum, self.k - 1)[self.k - 1]
        return rows[~(op_sum > kth)]  # NaN sums are kept, as top() orders them last

    def block(self, data) -> PairTable:
        rows = data.valid_pairs()
        if data.have[0, rows].all() and data.have[1, rows].all():
            table = self._evaluate(data, self._candidates(data, rows)).top(self.k)
            table.evaluated = len(rows)  # every valid pair's metrics were computed
            return table
        lb = data.op_lower_bound(rows)
        t = data.hints.get(self.name, math.inf)
        keep = lb <= t
        rows, lb = rows[keep], lb[keep]
        order = np.lexsort((rows, lb))
        rows, lb = rows[order], lb[order]
        table = PairTable()
        # The first K give a threshold; after that, small chunks stop close to where the
        # bound passes it (doubling chunks overshot by up to 2x).
        done, chunk = 0, max(self.k, self.chunk)
        while done < len(rows):
            idx = rows[done : done + chunk]
            done += len(idx)
            chunk = self.chunk
            table = PairTable.concat(table, self._evaluate(data, idx)).top(self.k)
            t = min(t, self.threshold(table))
            if done < len(rows) and lb[done] > t:
                break
        return table

    def merge(self, a: PairTable, b: PairTable) -> PairTable:
        return PairTable.concat(a, b).top(self.k)
