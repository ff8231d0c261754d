"""The one core call per dense block (opah.engine.dense) against the stage-by-stage path.

Both paths evaluate each curve with the same core functions, so every reduced value must be
the same bits; the stage-by-stage path is the reference (its stages are tested on their own
against numpy and the paper elsewhere). The OP the core sums is checked against
``Objective.op`` of the same metrics, bit for bit.
"""

from __future__ import annotations

import numpy as np
import pytest

import opah
from opah import _core
from opah.engine import cells as C
from opah.engine import dense, dense_chunk
from opah.engine.block import BlockData
from opah.engine.free_block import sweep_spec
from opah.engine.stream import root_seed
from opah.engine.sweep import make_reducers
from opah.paper.examples import paper


def _both(sc, monkeypatch, **kw):
    """(one call per block, stage by stage, dense core calls made) of one sweep (not by
    chunks of blocks: tests/engine/test_dense_chunk.py compares those with this path)."""
    monkeypatch.setattr(dense_chunk, "ENABLED", False)
    calls = []
    real = _core.dense_block

    def counted(*a, **k):
        calls.append(1)
        return real(*a, **k)

    monkeypatch.setattr(_core, "dense_block", counted)
    fused = opah.sweep(sc, threads=1, **kw)
    monkeypatch.setattr(dense, "ENABLED", False)
    staged = opah.sweep(sc, threads=1, **kw)
    monkeypatch.setattr(dense, "ENABLED", True)
    return fused, staged, len(calls)


@pytest.mark.parametrize("cells", [True, False])
def test_a_default_sweep_is_the_same_either_way(cells, monkeypatch):
    monkeypatch.setattr(C, "ENABLED", cells)
    fused, staged, calls = _both(paper(1), monkeypatch, samples=3000, seed=4, block_size=1024)
    assert calls == 10 * 3  # every block of the ten polygons
    assert fused == staged
    assert fused.pareto is not None and len(fused.pareto) > 0
    assert int(fused.counts.valid_curves.sum()) > 0


@pytest.mark.parametrize(
    "weights, normalize", [([0.1, 0.2, 0.3, 0.4], "none"), ([0.0, 0.5, 0.0, 0.5], "chord")]
)
def test_other_objectives_and_reducers_are_the_same(weights, normalize, monkeypatch):
    sc = paper(2).replace(weights=weights, normalize=normalize)
    for reducers, pareto in (
        (("summary",), "epsilon"),
        (("pareto", "best"), "epsilon"),
        (("counts", "summary", "best", "pareto"), "exact"),
    ):
        fused, staged, calls = _both(
            sc, monkeypatch, samples=1500, seed=7, block_size=512, reducers=reducers, pareto=pareto
        )
        assert calls > 0
        assert fused == staged, reducers


def test_a_pruned_plan_keeps_its_own_path(monkeypatch):
    _, _, calls = _both(paper(1), monkeypatch, samples=500, seed=1, reducers=("counts", "best"))
    assert calls == 0  # the best-K reducer prunes metrics: no block computes them all


def test_the_blocks_values_are_the_stage_by_stage_ones():
    sc = paper(1)
    spec = sweep_spec(sc.replace(samples=4000), root_seed(2), "uniform", 2048)
    reds = tuple(r.prepare(spec) for r in make_reducers(("summary", "pareto"), 10))
    req = dense.request(spec, reds)
    assert req is not None and req.summary and req.archive is not None
    for k, b in ((0, 0), (3, 1), (9, 1)):
        got = dense.dense_block(spec, k, b, req)
        want = BlockData(spec, k, b)
        assert np.array_equal(got.margin_clearance, want.margin_clearance)
        assert np.array_equal(got.valid, want.valid)
        for side in (0, 1):
            rows = want.valid_rows(side)
            met = want.metrics(side, rows)
            mine = got.metrics(side, rows)
            for name in opah.METRICS:
                assert np.array_equal(mine[name], met[name]), name
            # The core's OP is Objective.op of the same metrics, bit for bit.
            assert np.array_equal(got.op_rows[side, rows], spec.op(met))
            assert np.isnan(got.op_rows[side, ~want.valid[side]]).all()
