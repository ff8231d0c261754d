"""What every block of a sweep needs to know: the scenario, the stream, derived constants.

A :class:`SweepSpec` is what travels to workers (it pickles; the scene's mesh travels as
arrays). Nothing in it depends on the executor.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .. import _core
from ..objectives import PRIMARY, SOURCES
from ..scenario import Scenario
from ..scene.scene import as_scene
from . import cells as _cells
from .bound import OpBound
from .cells import ClearCells
from .stream import Stream

#: Polygons whose λ-cells a process keeps (each up to 64³ cells: about 2.3 MiB).
CELL_CACHE = 4


@dataclass(frozen=True)
class SweepSpec:
    #: The class of a block's data, when not :class:`~opah.engine.block.BlockData` (a
    #: family that draws its polygons, :mod:`opah.engine.free_block`).
    block_class = None

    scenario: Scenario
    stream: Stream

    @cached_property
    def polygons(self) -> np.ndarray:
        """(m, 4, 3) the candidate polygons."""
        return self.scenario.polygons()

    @property
    def n_polygons(self) -> int:
        return len(self.polygons)

    @property
    def total_blocks(self) -> int:
        return self.n_polygons * self.stream.blocks_per_polygon

    def blocks(self) -> list[tuple[int, int]]:
        """Every (polygon, block), in canonical order."""
        nb = self.stream.blocks_per_polygon
        return [(k, b) for k in range(self.n_polygons) for b in range(nb)]

    def polygon_bound(self, polygon: int) -> OpBound | None:
        """The certified lower bound of OP of polygon ``polygon``, from the scenario's
        objective (None: it has none); built on first use, as a scenario may have 10⁵
        polygons and a pruned sweep needs few of them."""
        cache = self.__dict__.setdefault("_bounds", {})
        if polygon not in cache:
            cache[polygon] = OpBound.for_objective(self.polygons[polygon], self.scenario.objective)
        return cache[polygon]

    @property
    def batch_blocks(self) -> int:
        """Blocks a task runs as one batch (:meth:`BlockData.batch`): as many as fill
        :attr:`Stream.block_size` pairs when every polygon has one block too small for λ-cells
        (many polygons, few samples each), else 1. Only the work depends on it."""
        st = self.stream
        if self.block_class is not None:  # a spec with blocks of its own kind
            return 1
        if st.blocks_per_polygon != 1 or _cells.worth_building(2 * st.samples):
            return 1
        return max(1, st.block_size // max(1, st.samples))

    def evaluate_rows(
        self, row_polygon, shapes, *, metrics=False, clearance=False, cancel=None
    ) -> dict[str, np.ndarray]:
        """Per row s, the :attr:`metric_names` columns (``metrics``) and the margin pass's
        clearance (``clearance``, as :func:`opah.batch_clearance` with the scenario's margin)
        of the curve ``shapes[s]`` on polygon ``row_polygon[s]``: the values the one-polygon
        calls give, in one core call for all polygons (the columns of other sources than
        the metrics, e.g. the smoothness terms, one call per polygon)."""
        row_polygon = np.asarray(row_polygon, dtype=np.int64)
        ids, local = np.unique(row_polygon, return_inverse=True)
        cp = np.ascontiguousarray(self.polygons[ids], dtype=np.float64)
        sc = self.scenario
        shapes = np.ascontiguousarray(shapes, dtype=np.float64)
        out = dict(
            _core.batch_evaluate_runs(
                cp,
                np.ascontiguousarray(local, dtype=np.int64),
                shapes,
                "any",
                as_scene(sc.obstacles).core if clearance else None,
                float(sc.tool_radius),
                float(sc.margin) if clearance else None,
                None,
                metrics,
                cancel,
            )
        )
        for s in sc.objective.sources if metrics else ():
            if s == PRIMARY:
                continue
            src = SOURCES[s]
            extra = {n: np.empty(len(row_polygon)) for n in src.columns}
            for j, k in enumerate(ids):
                rows = np.flatnonzero(local == j)
                got = src.compute(self.polygons[k], shapes[rows], cancel=cancel)
                for n in src.columns:
                    extra[n][rows] = got[n]
            out.update(extra)
        return out

    def cells(self, polygon: int, cancel=None) -> ClearCells | None:
        """The certified λ-cells of polygon ``polygon``, built on demand in each process.

        None when they are off or not worth building (see :mod:`opah.engine.cells`). The
        last :data:`CELL_CACHE` polygons' cells are kept (blocks come in polygon order), so
        memory stays a few MiB however many polygons a scenario has.
        """
        if not _cells.ENABLED:
            return None
        cache = self.__dict__.setdefault("_cells", OrderedDict())
        lock = self.__dict__.setdefault("_cells_lock", threading.Lock())
        with lock:  # threads of one process share one build per polygon
            if polygon in cache:
                cache.move_to_end(polygon)
                return cache[polygon]
            sc = self.scenario
            box = self.stream.box
            cells = ClearCells.build(
                self.polygons[polygon],
                sc.obstacles,
                sc.tool_radius,
                sc.margin,
                box.low,
                box.high,
                2 * self.stream.samples,
                cancel=cancel,
            )
            cache[polygon] = cells
            while len(cache) > CELL_CACHE:
                cache.popitem(last=False)
            return cells

    @property
    def metric_names(self) -> tuple[str, ...]:
        """The metric columns a block computes: :data:`opah.METRICS`, and those of the other
        terms the scenario's objective weighs (:attr:`opah.objectives.Objective.columns`)."""
        return self.scenario.objective.columns

    def batch_metrics(self, points, shapes, cancel=None) -> dict[str, np.ndarray]:
        """The :attr:`metric_names` columns of the curves ``shapes`` on ``points``."""
        return self.scenario.objective.evaluate(points, shapes, cancel=cancel)

    def op(self, metrics) -> np.ndarray:
        """OP of metric arrays under the scenario's objective."""
        return np.asarray(self.scenario.objective.op(metrics), dtype=float)

    def __getstate__(self):
        return {"scenario": self.scenario, "stream": self.stream}

    def __setstate__(self, state):
        object.__setattr__(self, "scenario", state["scenario"])
        object.__setattr__(self, "stream", state["stream"])
