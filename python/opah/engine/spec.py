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

from ..curve.bezier import METRICS
from ..curve.smoothness import SMOOTHNESS, batch_smoothness
from ..evaluate import batch_metrics
from ..objectives import op_value
from ..scenario import Scenario
from . import cells as _cells
from .bound import OpBound, op_scale
from .cells import ClearCells
from .stream import Stream

#: Polygons whose λ-cells a process keeps (each up to 64³ cells: about 2.3 MiB).
CELL_CACHE = 4


@dataclass(frozen=True)
class SweepSpec:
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
    def bounds(self) -> tuple[OpBound, ...]:
        sc = self.scenario
        scale = op_scale(sc.chord, sc.normalize)
        return tuple(OpBound.of(p, sc.weights, scale) for p in self.polygons)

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
        """The metric columns a block computes: :data:`opah.METRICS`, and the smoothness
        terms (:data:`opah.curve.SMOOTHNESS`) when the scenario weighs them."""
        return (*METRICS, *SMOOTHNESS) if any(self.scenario.smoothness_weights) else METRICS

    def batch_metrics(self, points, shapes, cancel=None) -> dict[str, np.ndarray]:
        """The :attr:`metric_names` columns of the curves ``shapes`` on ``points``."""
        met = dict(batch_metrics(points, shapes, domain="any", cancel=cancel))
        if len(self.metric_names) > len(METRICS):
            met.update(batch_smoothness(points, shapes, domain="any", cancel=cancel))
        return met

    def op(self, metrics) -> np.ndarray:
        """OP (Eq. 7, plus the smoothness terms the scenario weighs) of metric arrays under
        the scenario's weights and normalisation."""
        sc = self.scenario
        return np.asarray(
            op_value(metrics, sc.weights, sc.chord, sc.normalize, sc.smoothness_weights),
            dtype=float,
        )

    def __getstate__(self):
        return {"scenario": self.scenario, "stream": self.stream}

    def __setstate__(self, state):
        object.__setattr__(self, "scenario", state["scenario"])
        object.__setattr__(self, "stream", state["stream"])
