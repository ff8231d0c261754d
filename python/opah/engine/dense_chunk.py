"""Several dense blocks of one polygon in one core call, reduced there
(``opah._core.dense_chunk``).

With the built-in reducers of a full-distribution sweep (counts, summary, best, the
ε-archive: the defaults), each block used to come back to Python as every valid curve's
metrics, and each reducer then made a partial of it (numpy per block) for the engine to
merge. Here the core evaluates up to :data:`CHUNK` consecutive blocks of one polygon, each
as :func:`opah.engine.dense.evaluate`'s one call does, and reduces them as those reducers do:
counts and histograms add, min and max are taken, the best K is the best K of the blocks',
and the archive of the blocks' archives is that of their union. Each block's correctly
rounded sum stays apart (it is part of the summaries' definition) and is added exactly here.
So a chunk's partials merge to the same bits as its blocks' partials
(``tests/engine/test_dense_chunk.py`` compares the two); only the time changes.

Reducers of other types (a user's own, a subclass, the exact front, streamed rows) keep the
per-block path, and so does a chunk whose exact sum overflows (the per-block path then sums
that block's values itself).
"""

from __future__ import annotations

import math

import numpy as np

from .. import _core
from ..curve.bezier import METRICS
from ..scene.scene import as_scene
from . import dense, exact
from .histogram import LogHistogram
from .reducers import BestPairs, EpsilonFront, MetricSummary, ValidCounts
from .reducers.best import PairTable
from .reducers.counts import SparseCounts
from .reducers.front import Front
from .reducers.summary import SUMMARY_METRICS, MetricStats

#: Off: every block takes the per-block path (the tests compare both).
ENABLED = True
#: Blocks per core call at most: a call's work stays small next to a second (Ctrl-C) and
#: its outputs are only the partials; the Python per call is then shared by this many.
CHUNK = 8
#: Blocks per in-process task at most (:class:`opah.engine.grouping.Groups`), when the
#: chunks apply: each task then makes one core call.
IN_PROCESS = 4
_FUSED = (ValidCounts, MetricSummary, BestPairs, EpsilonFront)


def applies(spec, reducers, req) -> bool:
    """Whether the blocks of ``spec`` under ``reducers`` go by chunks: the one-call request
    ``req`` (:func:`opah.engine.dense.request`) holds, every reducer is one of the four built-in
    types exactly, and the metric columns are :data:`opah.METRICS`."""
    return (
        ENABLED
        and req is not None
        and all(type(r) in _FUSED for r in reducers)
        and tuple(spec.metric_names) == METRICS
    )


def runs(blocks) -> list[tuple[int, list[int]]]:
    """``blocks`` [(polygon, block), …] as (polygon, [block, …]) runs of consecutive blocks of
    one polygon, at most :data:`CHUNK` each, in order."""
    out: list[tuple[int, list[int]]] = []
    for k, b in blocks:
        if out and out[-1][0] == k and len(out[-1][1]) < CHUNK:
            out[-1][1].append(b)
        else:
            out.append((k, [b]))
    return out


def reduce_chunk(spec, polygon: int, blocks, reducers, req, hints, cancel=None):
    """A tuple of partials, one per reducer, of blocks ``blocks`` of polygon ``polygon``: the
    partials the per-block path's would merge to. None when a block's exact sum overflowed
    (the caller then takes the per-block path)."""
    sc = spec.scenario
    st = spec.stream
    args = []
    for b in blocks:
        first, n = st.block_rows(b)
        shapes = st.pair_shapes(polygon, b).reshape(2 * n, 3)
        args.append((shapes, np.arange(first, first + n, dtype=np.int64)))
    best = next((r for r in reducers if isinstance(r, BestPairs)), None)
    a = req.archive
    archive_arg = None
    if a is not None:
        assert a.lo is not None and a.widths is not None
        hint = hints.get(a.name)
        archive_arg = (
            tuple(a.lo.tolist()),
            tuple(a.widths.tolist()),
            np.ascontiguousarray(np.zeros((0, 4)) if hint is None else hint, dtype=np.float64),
        )
    out = _core.dense_chunk(
        np.ascontiguousarray(spec.polygons[polygon], dtype=np.float64),
        int(polygon),
        args,
        as_scene(sc.obstacles).core,
        float(sc.tool_radius),
        float(sc.margin),
        list(req.op_terms),
        req.summary,
        0 if best is None else best.k,
        dense.cells_arg(spec.cells(polygon, cancel=cancel)),
        archive_arg,
        cancel,
    )
    if req.summary and out["overflow"]:
        return None
    return tuple(_partial(r, spec, polygon, out) for r in reducers)


def _partial(r, spec, polygon: int, out):
    if isinstance(r, ValidCounts):
        counts = out["counts"].reshape(3, 1)
        return SparseCounts(np.array([polygon], np.int64), counts, spec.n_polygons)
    if isinstance(r, MetricSummary):
        return {polygon: dict(zip(SUMMARY_METRICS, _stats(out), strict=True))}
    if isinstance(r, BestPairs):
        k = len(out["best_sample"])
        return PairTable(
            np.full(k, polygon, np.int64),
            out["best_sample"],
            out["best_shape"],
            out["best_metrics"],
            out["best_op"],
            int(out["counts"][2]),
        )
    assert isinstance(r, EpsilonFront)
    m = len(out["archive_sample"])
    return Front(
        np.full(m, polygon, np.int64),
        out["archive_sample"],
        out["archive_side"],
        out["archive_objectives"],
        out["archive_shape"],
    )


def _stats(d) -> list[MetricStats]:
    """The seven MetricStats of a chunk: the core's merged entries, the sum the exact sum of
    the blocks' correctly rounded sums (as MetricStats.merge adds them)."""
    ho, hid, hc = d["hist_offsets"], d["hist_ids"], d["hist_counts"]
    sums = d["block_sums"]
    out = []
    for c in range(len(SUMMARY_METRICS)):
        count, nonfinite = int(d["count"][0, c]), int(d["nonfinite"][0, c])
        if count == 0:
            out.append(MetricStats(nonfinite=nonfinite))
            continue
        total: list[float] = []
        for s in sums[:, c].tolist():
            if not math.isnan(s):  # a block without finite values adds nothing
                exact.add(total, s)
        hist = LogHistogram(
            hid[ho[c] : ho[c + 1]].copy(),
            hc[ho[c] : ho[c + 1]].copy(),
            int(d["zeros"][0, c]),
            int(d["negatives"][0, c]),
        )
        out.append(
            MetricStats(count, float(d["min"][0, c]), float(d["max"][0, c]), total, hist, nonfinite)
        )
    return out
