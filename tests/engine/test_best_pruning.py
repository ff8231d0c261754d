"""The best-K reducer under a bound tight enough to prune: with OP = jerk only, the certified
bound is OP × (1 − 1e-6) (opah.engine.bound), so a threshold one pair too low prunes the K-th
best pair. Whatever order the blocks come in, the best K equal those of evaluating every pair
(numpy, without the engine), and the pairs evaluated are counted."""

from __future__ import annotations

import numpy as np
import pytest

import opah
from opah.engine import BestPairs
from opah.engine import bound as B
from opah.engine.run import reduce_group
from opah.engine.spec import SweepSpec
from opah.engine.stream import Stream
from opah.paper.examples import paper

BLOCK = 64
SAMPLES = 600
SEED = 7


@pytest.fixture(scope="module")
def scenario():
    return paper(
        1, candidates=[[0, 1], [14, 15], [16, 17]], samples=SAMPLES, seed=SEED, weights=(1, 0, 0, 0)
    )


def _spec(sc):
    return SweepSpec(
        sc, Stream(np.random.SeedSequence(SEED), SAMPLES, sc.shape_box, block_size=BLOCK)
    )


@pytest.fixture(scope="module")
def every_pair(scenario):
    """(OP_sum, polygon, sample) of every valid pair, sorted: OP = O_J / D² (the chord
    normalisation of the jerk term), each curve's jerk energy from opah.batch_metrics."""
    spec = _spec(scenario)
    rows = []
    for k, p in enumerate(scenario.polygons()):
        parts = [spec.stream.shapes(k, b) for b in range(spec.stream.blocks_per_polygon)]
        ok, op = [], []
        for side in (0, 1):
            sh = np.concatenate([part[side] for part in parts])
            ok.append(
                opah.check_obstacles(p, sh, scenario.obstacles, scenario.margin, domain="any")
            )
            op.append(opah.batch_metrics(p, sh, domain="any")["jerk_energy"] / scenario.chord**2)
        rows += [(op[0][i] + op[1][i], k, int(i)) for i in np.flatnonzero(ok[0] & ok[1])]
    rows.sort()
    return rows


def _orders(spec):
    blocks = spec.blocks()
    rng = np.random.default_rng(0)
    return [blocks, blocks[::-1]] + [
        [blocks[i] for i in rng.permutation(len(blocks))] for _ in range(4)
    ]


def _check_best(table, want):
    np.testing.assert_array_equal(table.polygon, [k for _, k, _ in want])
    np.testing.assert_array_equal(table.sample, [i for *_, i in want])
    np.testing.assert_allclose(table.op_sum, [v for v, *_ in want], rtol=1e-14, atol=0)


@pytest.mark.parametrize("k", [1, 2, 5, 25])
def test_the_best_k_survive_a_tight_bound_in_any_block_order(scenario, every_pair, k):
    spec = _spec(scenario)
    assert len(spec.blocks()) > 20 and len(every_pair) > 100
    for blocks in _orders(spec):
        (best,) = reduce_group(spec, blocks, (BestPairs(k),))
        _check_best(best, every_pair[:k])
    # The sweep itself, which orders the polygons by their centre curve.
    r = opah.sweep(scenario, reducers=(BestPairs(k),), block_size=BLOCK, threads=1)
    _check_best(r.best, every_pair[:k])


def test_the_tight_bound_prunes_and_the_pairs_evaluated_are_counted(
    scenario, every_pair, monkeypatch
):
    spec = _spec(scenario)
    valid = len(every_pair)
    pruned = opah.sweep(scenario, reducers=(BestPairs(5),), block_size=BLOCK, threads=1)
    assert 5 <= pruned.stats["evaluated_pairs"] < valid / 2
    # A bound of −inf prunes nothing: then every valid pair is evaluated once, in any
    # grouping of the blocks into tasks.
    monkeypatch.setattr(B.OpBound, "__call__", lambda self, shapes: np.full(len(shapes), -np.inf))
    full = opah.sweep(scenario, reducers=(BestPairs(5),), block_size=BLOCK, threads=1)
    assert full.stats["evaluated_pairs"] == valid
    _check_best(full.best, every_pair[:5])
    blocks = spec.blocks()
    (one,) = reduce_group(spec, blocks, (BestPairs(5),))
    assert one.evaluated == valid
    halves = [reduce_group(spec, part, (BestPairs(5),))[0] for part in (blocks[:7], blocks[7:])]
    assert BestPairs(5).merge(*halves).evaluated == valid
