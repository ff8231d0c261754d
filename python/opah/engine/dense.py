"""A dense block in one core call: the margin check, the valid curves' metrics and OP, their
summaries and ε-archive (``opah._core.dense_block``).

A block whose reducers read every valid curve ("summary", "pareto": no pruning) used to walk
its samples once per stage (cells and margin check, metrics of each side, OP, summaries,
archive), each stage a core call fed with arrays built in Python. :func:`request` says,
once per task, whether the reducers allow the one call and what it must return;
:func:`evaluate` fills a :class:`~opah.engine.block.BlockData` from it. Every value is the
bits the separate calls give (``tests/engine/test_dense_block.py`` compares the two paths),
so only the time changes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _core
from ..curve.bezier import METRICS
from ..objectives import PRIMARY
from ..scene.scene import as_scene
from .block import BlockData
from .reducers import EpsilonFront, MetricSummary

#: Off: every block takes the stage-by-stage path (the tests compare both).
ENABLED = True


@dataclass(frozen=True)
class Request:
    """What a task's dense blocks compute: OP's terms as (METRICS column, scale or None,
    weight), the summaries or not, and the ε-archive (its reducer) or None."""

    op_terms: tuple[tuple[int, float | None, float], ...]
    summary: bool
    archive: EpsilonFront | None


def request(spec, reducers) -> Request | None:
    """The one-call request for blocks of ``spec`` under ``reducers``, or None when the
    blocks take the stage-by-stage path: a family with blocks of its own kind, an objective
    with terms outside :data:`opah.METRICS`, or no reducer that reads every valid curve
    (then the best-K reducer prunes metrics by the certified bound, which is cheaper)."""
    if not ENABLED or spec.block_class is not None:
        return None
    if not any(r.needs_every_valid_curve for r in reducers):
        return None
    obj = spec.scenario.objective
    if obj.sources != (PRIMARY,):
        return None
    scale = obj.scale
    terms = tuple(
        (METRICS.index(t.metric), float(scale[i]) if obj.normalize == "chord" else None, w)
        for i, (t, w) in enumerate(zip(obj.terms, obj.values, strict=True))
        if t.source == PRIMARY
    )
    archive = next((r for r in reducers if isinstance(r, EpsilonFront) and r.lo is not None), None)
    return Request(terms, any(isinstance(r, MetricSummary) for r in reducers), archive)


def cells_arg(cells):
    """The core calls' ``cells`` argument of λ-cells ``cells`` (a ClearCells or None)."""
    if cells is None:
        return None
    return (
        tuple(cells.low.tolist()),
        tuple(cells.high.tolist()),
        np.ascontiguousarray(cells.verdict, dtype=np.int8),
        float(cells.clear_value),
        float(cells.blocked_value),
    )


def evaluate(data, req: Request, cells, cancel=None) -> None:
    """Fills ``data`` (a single block's BlockData with its shapes and samples set) from one
    core call: margin_clearance, valid, the valid rows' metrics and OP (``op_rows``), and
    ``data.core``: the summaries' segment_stats entries ("summary") and the rows
    the archive keeps ("pareto", indices into the 2n rows: side · n + row)."""
    spec = data.spec
    sc = spec.scenario
    n = data.n
    archive_arg = None
    a = req.archive
    if a is not None:
        assert a.lo is not None and a.widths is not None
        hint = data.hints.get(a.name)
        archive_arg = (
            int(data.polygon),
            np.ascontiguousarray(data.samples, dtype=np.int64),
            tuple(a.lo.tolist()),
            tuple(a.widths.tolist()),
            np.ascontiguousarray(np.zeros((0, 4)) if hint is None else hint, dtype=np.float64),
        )
    out = _core.dense_block(
        np.ascontiguousarray(spec.polygons[data.polygon], dtype=np.float64),
        data.shapes.reshape(2 * n, 3),
        as_scene(sc.obstacles).core,
        float(sc.tool_radius),
        float(sc.margin),
        list(req.op_terms),
        req.summary,
        cells_arg(cells),
        archive_arg,
        cancel,
    )
    # NaN on the invalid rows, which are never read (have is False there).
    data._finish(out["clearance"], out["metrics"].reshape(2, n, len(METRICS)))
    data.op_rows = out["op"].reshape(2, n)
    data.core = {"pareto": out["archive"]} if a is not None else {}
    if req.summary:
        data.core["summary"] = out


def dense_block(spec, polygon: int, block: int, req: Request, hints=None, cancel=None):
    """Block ``block`` of polygon ``polygon`` as a :class:`~opah.engine.block.BlockData`
    evaluated by :func:`evaluate` (the same values as ``BlockData(spec, polygon, block)``)."""
    data = BlockData.__new__(BlockData)
    data._setup(spec, [(polygon, block)], hints, cancel)
    data.polygon = polygon
    data.shapes = spec.stream.pair_shapes(polygon, block)
    evaluate(data, req, spec.cells(polygon, cancel=cancel), cancel)
    return data
