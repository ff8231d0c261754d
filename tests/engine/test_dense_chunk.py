"""Blocks by chunks (opah.engine.dense_chunk: several blocks of one polygon per core call,
reduced there) against the per-block path (one block per call, each reducer's own partial).

The chunk's reductions are exact merges of what the blocks' reducers compute, so every
result must be the same bits, for any grouping of the blocks into tasks and chunks; the
per-block path is the reference (tests/engine/test_dense_block.py checks it against the
stage-by-stage one).
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing

import numpy as np
import pytest

import opah
from opah import _core
from opah.engine import cells as C
from opah.engine import dense, dense_chunk
from opah.engine.free_block import sweep_spec
from opah.engine.reducers import MetricSummary
from opah.engine.run import _unit_parts
from opah.engine.stream import root_seed
from opah.engine.sweep import make_reducers
from opah.paper.examples import paper


def _both(sc, monkeypatch, **kw):
    """(by chunks, block by block, blocks the chunk calls took) of one sweep."""
    blocks = []
    real = _core.dense_chunk

    def counted(*a, **k):
        blocks.append(len(a[2]))
        return real(*a, **k)

    monkeypatch.setattr(_core, "dense_chunk", counted)
    chunked = opah.sweep(sc, **kw)
    monkeypatch.setattr(dense_chunk, "ENABLED", False)
    single = opah.sweep(sc, **kw)
    monkeypatch.setattr(dense_chunk, "ENABLED", True)
    return chunked, single, blocks


@pytest.mark.parametrize("cells", [True, False])
@pytest.mark.parametrize("threads", [1, 2])
def test_a_default_sweep_is_the_same_by_chunks(cells, threads, monkeypatch):
    monkeypatch.setattr(C, "ENABLED", cells)
    chunked, single, blocks = _both(
        paper(1), monkeypatch, samples=5000, seed=4, block_size=512, threads=threads
    )
    assert sum(blocks) == 10 * 10  # every block went by chunks,
    assert max(blocks) > 1  # several per call
    assert chunked == single
    assert chunked.pareto is not None and len(chunked.pareto) > 1
    assert len(chunked.best) == 100


@pytest.mark.parametrize(
    "weights, normalize", [([0.1, 0.2, 0.3, 0.4], "none"), ([0.0, 0.5, 0.0, 0.5], "chord")]
)
def test_other_objectives_and_reducers_are_the_same(weights, normalize, monkeypatch):
    sc = paper(2).replace(weights=weights, normalize=normalize)
    for reducers in (("summary",), ("pareto", "best"), ("counts", "summary"), ("best", "summary")):
        chunked, single, blocks = _both(
            sc, monkeypatch, samples=1500, seed=7, block_size=256, reducers=reducers, keep=7
        )
        assert max(blocks) > 1, reducers
        assert chunked == single, reducers


def test_a_process_pool_by_chunks_is_the_in_process_sweep_block_by_block(monkeypatch):
    sc = paper(1)
    kw = {"samples": 3000, "seed": 2, "block_size": 256}
    # spawn: the parent's rayon threads must not be forked.
    with cf.ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        chunked = opah.sweep(sc, executor=pool, **kw)
    monkeypatch.setattr(dense_chunk, "ENABLED", False)
    assert chunked == opah.sweep(sc, threads=1, **kw)


def _parts_by_blocks(spec, reds, req, k, blocks, hints):
    out = None
    for b in blocks:
        p = _unit_parts(spec, [(k, b)], reds, req, hints, None)
        out = (
            p if out is None else tuple(r.merge(a, q) for r, a, q in zip(reds, out, p, strict=True))
        )
    return out


@pytest.mark.parametrize("k, blocks", [(0, [0]), (3, [0, 1, 2, 3]), (9, [5, 6, 7])])
def test_a_chunks_partials_merge_as_its_blocks_do(k, blocks):
    """Chunk by chunk (the last block short), with the archive's hint from another polygon."""
    sc = paper(1)
    spec = sweep_spec(sc.replace(samples=1800), root_seed(5), "uniform", 256)
    reds = tuple(
        r.prepare(spec) for r in make_reducers(("counts", "summary", "best", "pareto"), 20)
    )
    req = dense.request(spec, reds)
    assert dense_chunk.applies(spec, reds, req)
    seed = _parts_by_blocks(spec, reds, req, 4, [0, 1], {})
    hints = {r.name: h for r, p in zip(reds, seed, strict=True) if (h := r.hint(p)) is not None}
    assert len(hints["pareto"]) > 0
    for h in ({}, hints):
        got = dense_chunk.reduce_chunk(spec, k, blocks, reds, req, h)
        want = _parts_by_blocks(spec, reds, req, k, blocks, h)
        assert got is not None
        for r, a, b in zip(reds, got, want, strict=True):
            assert a == b, r.name
        summary = got[1][k]
        assert summary["op"].count == got[0].counts[1, 0]


def test_an_overflowed_sum_takes_the_per_block_path(monkeypatch):
    real = _core.dense_chunk

    def overflowed(*a, **k):
        out = real(*a, **k)
        out["overflow"] = True
        return out

    monkeypatch.setattr(_core, "dense_chunk", overflowed)
    sc = paper(1)
    kw = {"samples": 1500, "seed": 3, "block_size": 256, "threads": 1}
    got = opah.sweep(sc, **kw)
    monkeypatch.setattr(dense_chunk, "ENABLED", False)
    assert got == opah.sweep(sc, **kw)


class OwnSummary(MetricSummary):
    name = "own"


def test_other_reducers_keep_the_per_block_path(monkeypatch):
    sc = paper(1)
    for reducers, pareto in (
        (("counts", "summary", "best", "pareto"), "exact"),
        (("best", OwnSummary()), "epsilon"),
    ):
        chunked, single, blocks = _both(
            sc, monkeypatch, samples=600, seed=1, block_size=256, reducers=reducers, pareto=pareto
        )
        assert blocks == []
        assert chunked == single


def test_runs_split_at_polygons_and_at_the_chunk_size():
    blocks = [(0, b) for b in range(dense_chunk.CHUNK + 2)] + [(1, 0), (2, 0), (2, 1)]
    got = dense_chunk.runs(blocks)
    assert got == [
        (0, list(range(dense_chunk.CHUNK))),
        (0, [dense_chunk.CHUNK, dense_chunk.CHUNK + 1]),
        (1, [0]),
        (2, [0, 1]),
    ]
    assert np.array_equal(np.concatenate([b for _, b in got]), [b for _, b in blocks])
