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

from ..scenario import Scenario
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

    @cached_property
    def bounds(self) -> tuple[OpBound | None, ...]:
        """The certified lower bound of OP per polygon, from the scenario's objective."""
        obj = self.scenario.objective
        return tuple(OpBound.for_objective(p, obj) for p in self.polygons)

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
