"""One block of a sweep: its draws, the certified margin check, and metrics on demand.

The margin check (paper Algorithm 3) decides every curve of the block: by its λ-cell when
the cell is certified as a whole (see :mod:`opah.engine.cells`), else by its own check. Metrics, the costly
part, are computed only for the curves a reducer asks for, and cached, so reducers that
need the same curves share one core call. Both core calls are per curve, so a curve's
values never depend on which other curves share its call.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

import numpy as np

from ..objectives import TERMS
from ..scene.clearance import batch_clearance
from .bound import op_lower_bound_rows
from .cells import UNDECIDED
from .spec import SweepSpec

SIDES = (0, 1)  # 0: the curve r(λ), 1: its partner r(λ*)


class CachedMetrics:
    """Metrics on demand, cached per curve: what a block of any family gives the reducers.

    A subclass holds ``spec``, ``columns``, ``valid`` (2, n), ``have`` (2, n) bool and
    ``_metrics`` (2, n, C), and fills the rows it is asked for in ``_compute(need)`` (need: the
    missing rows of each side).
    """

    spec: SweepSpec
    columns: tuple[str, ...]
    valid: np.ndarray
    have: np.ndarray
    _metrics: np.ndarray
    #: What the block's one core call already reduced, by reducer name (opah.engine.dense);
    #: empty on the stage-by-stage path.
    core: Mapping = MappingProxyType({})
    #: (2, n) OP of every valid curve (NaN elsewhere), when that call gave it; else None.
    op_rows: np.ndarray | None = None

    def _compute(self, need: list[np.ndarray]) -> None:
        raise NotImplementedError

    def _missing(self, side: int, rows: np.ndarray) -> np.ndarray:
        return rows[~self.have[side, rows]]

    def metrics(self, side: int, rows: np.ndarray) -> dict[str, np.ndarray]:
        """Metrics of the curves ``rows`` of one side, {name: (len(rows),)}."""
        rows = np.asarray(rows, dtype=np.int64)
        need = [np.zeros(0, np.int64), np.zeros(0, np.int64)]
        need[side] = self._missing(side, rows)
        self._compute(need)
        vals = self._metrics[side, rows]
        return {name: vals[:, j] for j, name in enumerate(self.columns)}

    def pair_metric_array(self, rows: np.ndarray) -> np.ndarray:
        """(len(rows), 2, C) the metrics of both curves of the pairs ``rows`` (columns as
        :attr:`columns`: :data:`opah.METRICS`, C = 6, unless the scenario weighs the
        smoothness terms), computed in one core call where missing."""
        rows = np.asarray(rows, dtype=np.int64)
        self._compute([self._missing(side, rows) for side in SIDES])
        return self._metrics[:, rows].transpose(1, 0, 2).copy()

    def op(self, side: int, rows: np.ndarray) -> np.ndarray:
        """(len(rows),) OP of the curves ``rows`` of one side."""
        return self.spec.op(self.metrics(side, rows))

    def valid_metrics(self, side: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(rows, values, op) of the valid curves of one side, computed once per block and
        shared by the reducers that read every valid curve: rows (n,) int64 ascending,
        values (n, C) their metric columns (:attr:`columns`), op (n,) their OP (elementwise,
        so the same bits as :meth:`op` of any subset)."""
        cache = self.__dict__.setdefault("_valid_metrics", {})
        got = cache.get(side)
        if got is None:
            rows = self.valid_rows(side)
            need = [np.zeros(0, np.int64), np.zeros(0, np.int64)]
            need[side] = self._missing(side, rows)
            self._compute(need)
            values = self._metrics[side, rows]
            if self.op_rows is not None:  # the one core call's OP: the same bits
                op = self.op_rows[side, rows]
            else:
                op = self.spec.op({name: values[:, j] for j, name in enumerate(self.columns)})
            got = cache[side] = (rows, values, op)
        return got

    def valid_rows(self, side: int) -> np.ndarray:
        return np.flatnonzero(self.valid[side])

    def valid_pairs(self) -> np.ndarray:
        """Rows whose two curves are both valid."""
        return np.flatnonzero(self.valid[0] & self.valid[1])


class BlockData(CachedMetrics):
    """The draws and the margin check of block ``block`` of polygon ``polygon``, or (with
    :meth:`batch`) of several (polygon, block) pairs at once, their rows one after another.

    Attributes:
        pairs: the (polygon, block) pairs, in order; ``segments`` (len(pairs) + 1,) the
            offsets of their rows.
        polygon: the polygon of a single block (None for a batch); ``row_polygon`` (n,)
            int64 the polygon of every row.
        shapes: (2, n, 3) λ (side 0) and λ* (side 1) of the n pairs.
        samples: (n,) the pairs' sample indices within their polygons.
        valid: (2, n) bool, clearance ≥ margin (certified).
        margin_clearance: (2, n) the margin pass's values (see :func:`opah.batch_clearance`);
            for curves decided by their λ-cell, margin + G when clear (a certified lower
            bound) and margin − G when blocked (an upper bound); see ClearCells.
        hints: {reducer name: hint} from the sweep so far (see Reducer.hint), e.g. the
            current K-th best OP_sum: pairs whose certified bound exceeds it cannot enter
            the best K.

    Every value is per curve: the same whichever block or batch the curve is computed in.
    """

    def __init__(
        self, spec: SweepSpec, polygon: int, block: int, hints: dict | None = None, cancel=None
    ):
        self._setup(spec, [(polygon, block)], hints, cancel)
        self.polygon: int | None = polygon
        self.shapes = spec.stream.pair_shapes(polygon, block)
        n = self.n
        sc = spec.scenario
        p = spec.polygons[polygon]
        both = self.shapes.reshape(2 * n, 3)  # a view: λ rows, then λ* rows
        cells = spec.cells(polygon, cancel=cancel)
        if cells is None:
            clear = batch_clearance(
                p, both, sc.obstacles, sc.tool_radius, sc.margin, domain="any", cancel=cancel
            )
        else:
            # Curves in a certified cell take the cell's bound; the rest are checked.
            verdict = cells.lookup(both)
            clear = cells.values(verdict)
            rest = np.flatnonzero(verdict == UNDECIDED)
            if len(rest):
                clear[rest] = batch_clearance(
                    p,
                    both[rest],
                    sc.obstacles,
                    sc.tool_radius,
                    sc.margin,
                    domain="any",
                    cancel=cancel,
                )
        self._finish(clear)

    @classmethod
    def batch(cls, spec: SweepSpec, pairs, hints: dict | None = None, cancel=None) -> BlockData:
        """The blocks ``pairs`` [(polygon, block), …] as one: one core call per stage for all
        of them. For polygons without λ-cells (:meth:`SweepSpec.batch_blocks` > 1)."""
        self = cls.__new__(cls)
        self._setup(spec, list(pairs), hints, cancel)
        self.polygon = None
        self.shapes = spec.stream.batch_shapes(self.pairs)
        # Each pair's two curves side by side: one run per polygon in the core, not two (the
        # values are per curve, whichever rows share the call).
        n = self.n
        order = np.arange(2 * n).reshape(2, n).T.reshape(-1)
        got = spec.evaluate_rows(
            np.repeat(self.row_polygon, 2), self.shapes.reshape(2 * n, 3)[order], clearance=True
        )["clearance"]
        clear = np.empty(2 * n)
        clear[order] = got
        self._finish(clear)
        return self

    def _setup(self, spec: SweepSpec, pairs, hints, cancel) -> None:
        self.spec = spec
        self.cancel = cancel  # an opah.CancelToken: a running core call stops within a chunk
        self.pairs = pairs
        self.hints = dict(hints or {})
        # Vectorised (Stream.block_rows of every block): a batch holds hundreds of blocks.
        kb = np.array(pairs, np.int64).reshape(-1, 2)
        st = spec.stream
        first = kb[:, 1] * st.block_size
        counts = np.minimum(st.block_size, st.samples - first)
        self.segments = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
        self.samples = np.arange(self.segments[-1], dtype=np.int64) - np.repeat(
            self.segments[:-1] - first, counts
        )
        self.row_polygon = np.repeat(kb[:, 0], counts)

    def _finish(self, clear: np.ndarray, metrics: np.ndarray | None = None) -> None:
        """Sets the margin pass's values and validity; ``metrics`` (2, n, C): every valid
        curve's metrics (the one core call's), else none computed yet."""
        n = self.n
        self.margin_clearance = clear.reshape(2, n)
        self.valid = self.margin_clearance >= self.spec.scenario.margin
        self.columns = self.spec.metric_names  # METRICS, and the smoothness terms when weighed
        if metrics is None:
            # Only rows marked in have are ever read: no need to fill (and fault in) the rest.
            self._metrics = np.empty((2, n, len(self.columns)))
            self.have = np.zeros((2, n), bool)
        else:
            self._metrics = metrics
            self.have = self.valid.copy()
        self._bound: np.ndarray | None = None

    @property
    def n(self) -> int:
        return len(self.samples)

    @property
    def control_points(self) -> np.ndarray:
        """(4, 3) the polygon of a single block."""
        assert self.polygon is not None, "a batch has several polygons"
        return self.spec.polygons[self.polygon]

    def _compute(self, need: list[np.ndarray]) -> None:
        """Computes the metrics of the rows ``need[side]`` of both sides in one core call."""
        counts = [len(r) for r in need]
        if not sum(counts):
            return
        shapes = np.concatenate([self.shapes[side, r] for side, r in enumerate(need)])
        if self.polygon is not None:
            met = self.spec.batch_metrics(self.control_points, shapes, cancel=self.cancel)
        else:
            # In row order, so that a polygon's rows of both sides are one run in the core.
            order = np.argsort(np.concatenate(need), kind="stable")
            rows = self.row_polygon[np.concatenate(need)[order]]
            got = self.spec.evaluate_rows(rows, shapes[order], metrics=True, cancel=self.cancel)
            met = {}
            for name in self.columns:
                met[name] = np.empty(len(order))
                met[name][order] = got[name]
        cols = np.stack([met[name] for name in self.columns], axis=1)
        self._metrics[0, need[0]] = cols[: counts[0]]
        self._metrics[1, need[1]] = cols[counts[0] :]
        for side, r in enumerate(need):
            self.have[side, r] = True

    def _batch_bound(self, rows: np.ndarray) -> np.ndarray:
        """(len(rows),) the OP bound of the pairs ``rows`` of a batch, every polygon in one
        core call: only those pairs (the valid ones, a fraction of a batch's), each pair's two
        curves side by side (one run per polygon). Each value is elementwise, so the same
        whichever rows share the call."""
        obj = self.spec.scenario.objective
        if not obj.bounded_by_paper_terms:
            return np.full(len(rows), -np.inf)
        ids, local = np.unique(self.row_polygon[rows], return_inverse=True)
        both = op_lower_bound_rows(
            self.spec.polygons[ids],
            np.repeat(local, 2),
            self.shapes[:, rows].transpose(1, 0, 2).reshape(-1, 3),
            *obj.part(TERMS),
        )
        return both[0::2] + both[1::2]

    def op_lower_bound(self, rows: np.ndarray) -> np.ndarray:
        """(len(rows),) certified lower bound of OP_sum of the pairs ``rows``."""
        rows = np.asarray(rows, dtype=np.int64)
        if self.polygon is None:
            return self._batch_bound(rows)
        if self._bound is None:
            # Over the whole block once: cheaper than gathering the rows' λ first, and each
            # value is the same elementwise arithmetic either way.
            bound = self.spec.polygon_bound(self.polygon)
            if bound is None:  # an objective without a certified bound: nothing is pruned
                self._bound = np.full(self.n, -np.inf)
            else:
                self._bound = bound(self.shapes[0]) + bound(self.shapes[1])
        return self._bound[rows]
