"""The ``"free"`` family on the sweep engine: its spec and its blocks.

:class:`FreeSweepSpec` is a :class:`~opah.engine.spec.SweepSpec` whose one slot (polygon 0)
draws a control polygon per sample (:mod:`opah.engine.free_stream`); its blocks are
:class:`FreeBlockData`, which the reducers read as they read a paper polygon's
:class:`~opah.engine.block.BlockData` (the same attributes and methods), so the executors,
groups, hints and merges are the engine's own and the result is bitwise the same for any
executor, worker or thread count.

Per block, as for the paper's families:

* the certified margin check of both curves of every sample on the sample's own polygon
  (the core's per-polygon clearance batch, as
  :func:`opah.per_polygon.batch_clearance_per_polygon`); the drawn A, B are not obstacles;
* metrics only where a reducer asks for them, in one core call per request (as
  :func:`opah.per_polygon.batch_metrics_per_polygon`, and the smoothness terms when
  weighed);
* OP under the scenario's objective, which for ``candidates = "free"`` has the distance
  term's weight moved onto length (:attr:`opah.Scenario.objective`), and its certified lower
  bound per sample: the exact jerk term (closed form, per row) plus weight × length ≥ chord
  (:class:`~opah.engine.bound.OpBound` with O_d weighing 0), less a relative 1e-6.

The λ-cells (:mod:`opah.engine.cells`) certify a λ box on one polygon; a free block has a
polygon per sample, so every curve takes its own check.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .. import _core
from ..control_region import region_of
from ..objectives import TERMS, Objective
from ..scenario import Scenario
from .block import CachedMetrics
from .bound import OpBound
from .free_stream import FreeStream
from .spec import SweepSpec
from .stream import BLOCK_SIZE, Stream

SIDES = (0, 1)


def sweep_spec(
    sc: Scenario, root: np.random.SeedSequence, sampling: str, block_size: int
) -> SweepSpec:
    """The spec of a sweep of ``sc``: a :class:`FreeSweepSpec` for ``candidates = "free"``,
    else the paper's :class:`~opah.engine.spec.SweepSpec`."""
    if sc.candidates == "free":
        return FreeSweepSpec.of(sc, root, sampling, block_size)
    return SweepSpec(sc, Stream(root, sc.samples, sc.shape_box, sampling, block_size))


def _per_polygon_source(source: str, points, shapes, cancel):
    # The stream's polygons and λ are checked: they go to the core as they are.
    if source == "metrics":
        return _core.batch_metrics_per_polygon(points, shapes, "any", cancel=cancel)
    if source == "smoothness":
        return _core.batch_smoothness_per_polygon(points, shapes, "any", cancel=cancel)
    raise NotImplementedError(f"the free family has no per-polygon batch for {source!r}")


@dataclass(frozen=True)
class FreeSweepSpec(SweepSpec):
    """The spec of a free-family sweep: ``stream`` is a :class:`FreeStream`."""

    stream: FreeStream  # type: ignore[assignment]

    @classmethod
    def of(
        cls,
        sc: Scenario,
        root: np.random.SeedSequence,
        sampling: str = "uniform",
        block_size: int = BLOCK_SIZE,
    ) -> FreeSweepSpec:
        stream = FreeStream(
            root,
            sc.samples,
            sc.shape_box,
            region_of(sc),
            tuple(sc.start.tolist()),
            tuple(sc.goal.tolist()),
            sampling,
            block_size,
        )
        return cls(sc, stream)

    @cached_property
    def polygons(self) -> np.ndarray:
        """(1, 4, 3) the chord polygon: the slot's stand-in where the engine asks for one
        polygon per slot (ordering slots, pilots); no curve is evaluated on it."""
        return self.scenario.chord_polygon[None]

    @property
    def objective(self) -> Objective:
        """OP of the free family: the scenario's (``candidates = "free"``), see the module doc."""
        return self.scenario.objective

    @cached_property
    def bound(self) -> OpBound | None:
        """The constants of the certified bound (jerk weight, the length part): O_d weighs 0,
        so they do not depend on the inner points; None when the objective has no bound."""
        obj = self.objective
        if not obj.bounded_by_paper_terms:
            return None
        return OpBound.of(self.polygons[0], *obj.part(TERMS))

    @property
    def bounds(self):  # the paper's per-polygon bounds: a free block uses its own
        raise AttributeError("a free-family sweep bounds OP per sample (FreeBlockData)")

    def cells(self, polygon: int, cancel=None):
        return None

    @property
    def metric_names(self) -> tuple[str, ...]:
        return self.objective.columns

    def batch_metrics(self, points, shapes, cancel=None) -> dict[str, np.ndarray]:
        """The :attr:`metric_names` columns: ``points`` (4, 3) one polygon for every row, or
        (S, 4, 3) one per row."""
        if np.ndim(points) == 2:
            return self.objective.evaluate(points, shapes, cancel=cancel)
        met: dict[str, np.ndarray] = {}
        for s in self.objective.sources:
            met.update(_per_polygon_source(s, points, shapes, cancel))
        return met

    def op(self, metrics) -> np.ndarray:
        return np.asarray(self.objective.op(metrics), dtype=float)


class FreeBlockData(CachedMetrics):
    """Block ``block`` of the free family: the interface of
    :class:`~opah.engine.block.BlockData`, with ``points`` (n, 4, 3) the samples' polygons."""

    spec: FreeSweepSpec

    def __init__(self, spec: FreeSweepSpec, polygon: int, block: int, hints=None, cancel=None):
        self.spec = spec
        self.cancel = cancel
        self.polygon = polygon
        self.block = block
        self.hints = dict(hints or {})
        first, n = spec.stream.block_rows(block)
        self.samples = np.arange(first, first + n, dtype=np.int64)
        self.shapes, self.points = spec.stream.draw(block)
        # The layout the reducers read (one (polygon, block) here; BlockData.batch has many).
        self.pairs = [(polygon, block)]
        self.segments = np.array([0, n], np.int64)
        self.row_polygon = np.full(n, polygon, np.int64)
        sc = spec.scenario
        both = self.shapes.reshape(2 * n, 3)  # λ rows, then λ* rows
        polys = np.concatenate([self.points, self.points])
        clear = _core.batch_clearance_per_polygon(
            polys, both, sc.obstacles.core, "any", sc.tool_radius, sc.margin, None, cancel=cancel
        )
        self.margin_clearance = clear.reshape(2, n)
        self.valid = self.margin_clearance >= sc.margin
        self.columns = spec.metric_names
        self._metrics = np.empty((2, n, len(self.columns)))
        self.have = np.zeros((2, n), bool)
        self._bound: np.ndarray | None = None

    @property
    def n(self) -> int:
        return len(self.samples)

    @property
    def control_points(self) -> np.ndarray:
        """(n, 4, 3) the samples' polygons (start, A, B, goal)."""
        return self.points

    def _compute(self, need: list[np.ndarray]) -> None:
        counts = [len(r) for r in need]
        if not sum(counts):
            return
        shapes = np.concatenate([self.shapes[side, r] for side, r in enumerate(need)])
        points = np.concatenate([self.points[r] for r in need])
        met = self.spec.batch_metrics(points, shapes, cancel=self.cancel)
        cols = np.stack([met[name] for name in self.columns], axis=1)
        self._metrics[0, need[0]] = cols[: counts[0]]
        self._metrics[1, need[1]] = cols[counts[0] :]
        for side, r in enumerate(need):
            self.have[side, r] = True

    def op_lower_bound(self, rows: np.ndarray) -> np.ndarray:
        """(len(rows),) certified lower bound of OP_sum of the pairs ``rows``."""
        if self._bound is None:
            b = self.spec.bound
            if b is None:
                self._bound = np.full(self.n, -np.inf)
            else:
                j = [
                    _core.batch_jerk_energy_per_polygon(self.points, self.shapes[side], "any")
                    for side in SIDES
                ]
                one = [(b.jerk_weight * x + b.constant) * (1.0 - 1e-6) for x in j]
                self._bound = one[0] + one[1]
        return self._bound[rows]


FreeSweepSpec.block_class = FreeBlockData  # type: ignore[assignment]
