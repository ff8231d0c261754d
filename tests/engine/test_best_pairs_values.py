"""The best-K reducer against every pair evaluated with numpy: each kept row's λ, λ*, metrics
and OP per side (not only its OP_sum), on every path a block can take (pruned by the bound in
chunks, every valid curve's metrics at hand with or without the one core call), K below and
above a block's valid pairs; ties broken by (polygon, sample); the threshold and hints."""

from __future__ import annotations

import math

import numpy as np
import pytest
from reducer_truth import every_curve, scenario, spec_of

from opah.curve.bezier import METRICS
from opah.engine import dense
from opah.engine.block import BlockData, CachedMetrics
from opah.engine.reducers import BestPairs, MetricSummary, PairTable
from opah.engine.run import reduce_group


@pytest.fixture
def sweep():
    # OP = O_J alone: the certified bound is OP × (1 − 1e-6), tight enough to prune.
    sc = scenario(weights=(1, 0, 0, 0))
    spec = spec_of(sc)
    return sc, spec, every_curve(sc, spec)


def _check_rows(table: PairTable, truth, want) -> None:
    """``table`` holds the pairs ``want`` [(OP_sum, polygon, sample)], in order, each with its
    own curves' values."""
    np.testing.assert_array_equal(table.polygon, [k for _, k, _ in want])
    np.testing.assert_array_equal(table.sample, [i for *_, i in want])
    assert table.polygon.dtype == table.sample.dtype == np.int64
    for row, (_, k, i) in enumerate(want):
        for s in (0, 1):
            np.testing.assert_array_equal(table.shape[row, s], truth.shape[k][s][i])
            np.testing.assert_array_equal(
                table.metrics[row, s], [truth.metrics[k][s][n][i] for n in METRICS]
            )
            assert table.op[row, s] == pytest.approx(truth.op[k][s][i], rel=1e-15)
            for n in ("length", "jerk_energy"):
                assert table.metric(n, s)[row] == truth.metrics[k][s][n][i]
    np.testing.assert_allclose(table.op_sum, [v for v, *_ in want], rtol=1e-15, atol=0)


@pytest.mark.parametrize("k", [1, 7, 100])
@pytest.mark.parametrize("path", ["pruned", "every curve", "every curve, staged"])
def test_the_best_rows_are_the_pairs_own_curves(sweep, k, path, monkeypatch):
    _sc, spec, truth = sweep
    want = truth.pairs()[:k]
    assert len(truth.pairs()) > 300
    best = BestPairs(k, chunk=5)
    reds = (best,) if path == "pruned" else (MetricSummary(), best)
    if path.endswith("staged"):
        monkeypatch.setattr(dense, "ENABLED", False)
    blocks = spec.blocks()
    (table,) = reduce_group(spec, blocks[::-1], reds)[-1:]
    _check_rows(table, truth, want)
    # Block by block, merged in another order: the same rows.
    parts = [reduce_group(spec, [b], reds)[-1] for b in blocks]
    total = best.empty(spec)
    for i in np.random.default_rng(k).permutation(len(parts)):
        total = best.merge(total, parts[i])
    _check_rows(total, truth, want)
    if path == "pruned":
        assert table.evaluated < len(truth.pairs())
    else:
        assert table.evaluated == total.evaluated == len(truth.pairs())


@pytest.mark.parametrize("weights", [(1, 0, 0, 0), (0.25, 0.25, 0.25, 0.25)])
@pytest.mark.parametrize("k", [1, 4, 30])
def test_any_valid_hint_keeps_the_best_k_and_a_tight_one_saves_work(k, weights):
    # OP = O_J alone has a bound tight to 1e-6; the default weights' is looser.
    sc = scenario(weights=weights)
    spec = spec_of(sc)
    truth = every_curve(sc, spec)
    want = truth.pairs()[:k]
    kth = want[-1][0]
    evaluated = {}
    for hint in (math.inf, 2 * kth, np.nextafter(kth, math.inf), kth):
        for chunk in (1, 3, 512):
            best = BestPairs(k, chunk=chunk)
            total = best.empty(spec)
            for kb in spec.blocks():
                part = best.block(BlockData(spec, *kb, {"best": hint}))
                assert part.evaluated <= len(_block_best(truth, spec, kb, 10**9))
                total = best.merge(total, part)
            _check_rows(total, truth, want)
            evaluated[hint, chunk] = total.evaluated
    assert evaluated[kth, 1] < evaluated[2 * kth, 1] < evaluated[math.inf, 1]
    # Smaller chunks stop closer to where the bound passes the threshold.
    assert evaluated[math.inf, 1] <= evaluated[math.inf, 512]


def test_ties_are_broken_by_polygon_then_sample():
    rng = np.random.default_rng(3)
    n = 40
    op = rng.choice([0.5, 1.0, 1.5], size=(n, 2))  # many equal OP_sums
    t = PairTable(
        rng.integers(0, 4, n),
        rng.permutation(n).astype(np.int64),
        rng.uniform(size=(n, 2, 3)),
        rng.uniform(size=(n, 2, len(METRICS))),
        op,
        evaluated=n,
    )
    keys = sorted(range(n), key=lambda i: (op[i].sum(), t.polygon[i], t.sample[i]))
    for k in (1, 5, n, n + 3):
        top = t.top(k)
        np.testing.assert_array_equal(top.sample, t.sample[keys[:k]])
        np.testing.assert_array_equal(top.polygon, t.polygon[keys[:k]])
        np.testing.assert_array_equal(top.shape, t.shape[keys[:k]])
        np.testing.assert_array_equal(top.metrics, t.metrics[keys[:k]])
        np.testing.assert_array_equal(top.op, t.op[keys[:k]])
        assert top.evaluated == n
    a, b = t.take(np.arange(25)), t.take(np.arange(25, n))
    a.evaluated, b.evaluated = 11, 29
    best = BestPairs(6)
    for x, y in ((a, b), (b, a)):
        m = best.merge(x, y)
        np.testing.assert_array_equal(m.sample, t.sample[keys[:6]])
        assert m.evaluated == 40


def test_an_empty_table_merges_as_nothing_whatever_its_columns():
    rng = np.random.default_rng(4)
    c = len(METRICS) + 2  # a block's columns with the smoothness terms
    t = PairTable(
        np.array([2, 0, 1]),
        np.array([5, 9, 1]),
        rng.uniform(size=(3, 2, 3)),
        rng.uniform(size=(3, 2, c)),
        np.array([[1.0, 2.0], [0.5, 0.25], [3.0, 0.0]]),
        evaluated=3,
    )
    e = PairTable(evaluated=4)
    for x, y in ((e, t), (t, e)):
        got = PairTable.concat(x, y)
        assert got == t and got.evaluated == 7 and got.metrics.shape == (3, 2, c)
        assert got is not t and got.polygon is not t.polygon
    both = PairTable.concat(t, t)
    assert len(both) == 6 and both.evaluated == 6
    np.testing.assert_array_equal(both.sample, [5, 9, 1, 5, 9, 1])
    np.testing.assert_array_equal(both.op_sum, [3.0, 0.75, 3.0] * 2)
    np.testing.assert_array_equal(both.metrics[3:], t.metrics)
    np.testing.assert_array_equal(both.shape[3:], t.shape)


def test_the_threshold_is_the_kth_op_sum_and_hints_keep_the_least():
    t = PairTable(
        np.zeros(4, np.int64),
        np.arange(4, dtype=np.int64),
        np.zeros((4, 2, 3)),
        np.zeros((4, 2, len(METRICS))),
        np.array([[0.5, 0.5], [1.0, 0.5], [1.0, 1.0], [2.0, 1.0]]),
    )
    assert BestPairs(3).threshold(t) == 2.0
    assert BestPairs(1).threshold(t) == 1.0
    assert BestPairs(4).threshold(t) == 3.0
    assert BestPairs(5).threshold(t) == math.inf
    best = BestPairs(3)
    assert best.hint(t) == 2.0
    assert best.hint(t, 1.5) == 1.5 and best.hint(t, 2.5) == 2.0
    assert BestPairs(5).hint(t, 7.0) == 7.0
    assert best.tighter(1.0, 2.0) == best.tighter(2.0, 1.0) == 1.0
    assert BestPairs(k=2.0, chunk=3.0).k == 2 and repr(BestPairs(9)) == "BestPairs(k=9)"


def _straight(polygons: int = 2):
    """Straight polygons along x at margin 0: every curve is valid and has curvature 0, so
    with curvature alone every OP_sum, and its certified bound, is exactly 0."""
    from opah.scenario import Scenario
    from opah.scene import Point

    points = [[1, 0, 0], [2, 0, 0], [1.5, 0, 0], [3, 0, 0]][: 2 * polygons]
    return Scenario(
        start=[0, 0, 0],
        goal=[4, 0, 0],
        obstacles=[Point(p) for p in points],
        candidates="rows",
        margin=0.0,
        weights=(0, 1, 0, 0),
        samples=300,
        seed=2,
    )


@pytest.mark.parametrize("k", [1, 5, 70])
def test_pairs_tied_at_the_threshold_are_kept_and_ranked_by_polygon_then_sample(k):
    # A bound equal to the threshold does not prune: the pair may still win on its
    # (polygon, sample). The first block evaluated here is polygon 1's last.
    sc = _straight()
    spec = spec_of(sc)
    want_polygon = [0] * min(k, 300) + [1] * max(0, k - 300)
    want_sample = list(range(k))
    for reds in ((BestPairs(k, chunk=4),), (MetricSummary(), BestPairs(k))):
        for blocks in (spec.blocks()[::-1], spec.blocks()):
            (best,) = reduce_group(spec, blocks, reds)[-1:]
            assert best.op_sum.tolist() == [0.0] * k
            assert best.polygon.tolist() == want_polygon and best.sample.tolist() == want_sample
    # One block holds the whole sweep: its partial is the result, K rows even when more tie.
    one = spec_of(_straight(1), block=512)
    assert one.blocks() == [(0, 0)]
    for reds in ((BestPairs(k),), (MetricSummary(), BestPairs(k))):
        (best,) = reduce_group(one, one.blocks(), reds)[-1:]
        assert len(best) == k and best.polygon.tolist() == [0] * k
        assert best.sample.tolist() == want_sample


def test_a_batch_of_tied_polygons_is_evaluated_past_the_first_chunk():
    # Both polygons in one batch, polygon 1's rows first: its first chunk sets the threshold
    # to 0, and polygon 0's pairs, tied at 0 and first by polygon, must still be evaluated.
    sc = _straight(2).replace(samples=100)
    spec = spec_of(sc, block=512)
    assert spec.batch_blocks == 5
    best = BestPairs(5, chunk=4)
    got = best.block(BlockData.batch(spec, [(1, 0), (0, 0)]))
    assert got.polygon.tolist() == [0] * 5 and got.sample.tolist() == [0, 1, 2, 3, 4]
    assert got.evaluated == 200


def _block_best(truth, spec, kb, k):
    """The best k pairs of block ``kb`` alone, [(OP_sum, polygon, sample)]."""
    first, n = spec.stream.block_rows(kb[1])
    return [r for r in truth.pairs() if r[1] == kb[0] and first <= r[2] < first + n][:k]


@pytest.mark.parametrize("weights", [(1, 0, 0, 0), (0.25, 0.25, 0.25, 0.25)])
@pytest.mark.parametrize("k", [1, 7, 50])
def test_each_blocks_partial_is_the_best_k_of_its_own_pairs(weights, k):
    # Blocks of 512: the OP-sum cut before the pair table (a partition at the K-th) works on
    # hundreds of pairs, and the default weights' looser bound runs the chunk loop.
    sc = scenario(weights=weights)
    spec = spec_of(sc, block=512)
    truth = every_curve(sc, spec)
    summary = MetricSummary()
    req = dense.request(spec, (summary, BestPairs(k)))
    assert req is not None
    for kb in spec.blocks():
        want = _block_best(truth, spec, kb, k)
        valid = len(_block_best(truth, spec, kb, 10**9))
        pruned = BestPairs(k, chunk=3).block(BlockData(spec, *kb))
        _check_rows(pruned, truth, want)
        assert pruned.evaluated <= valid
        staged = BlockData(spec, *kb)
        summary.block(staged)  # every valid curve's metrics, no OP rows from the core
        assert staged.op_rows is None
        _check_rows(BestPairs(k).block(staged), truth, want)
        fused = dense.dense_block(spec, *kb, req)
        assert fused.op_rows is not None
        got = BestPairs(k).block(fused)
        _check_rows(got, truth, want)
        assert got.evaluated == valid


class _Block(CachedMetrics):
    """A block whose every valid curve's metrics and OP are given (as the one core call
    gives them): OP = the first metric column."""

    def __init__(self, rng, n, k):
        self.columns = METRICS
        self.valid = rng.random((2, n)) < 0.8
        self._metrics = rng.random((2, n, len(METRICS)))
        self._metrics[..., 0] = rng.integers(0, 3 * n, (2, n)) / 7  # some equal sums
        self.have = self.valid.copy()
        self.op_rows = np.where(self.valid, self._metrics[..., 0], np.nan)
        self.row_polygon = rng.integers(0, 3, n)
        self.samples = rng.permutation(n).astype(np.int64)
        self.shapes = rng.random((2, n, 3))
        self.hints = {}

    def _compute(self, need):
        assert not any(len(r) for r in need), "only valid curves' metrics are read"


def test_the_kth_cut_keeps_every_pair_of_the_best_k():
    # Many blocks of random OP: the cut at the K-th least OP_sum (a partition) must never
    # drop a pair of the best K, nor keep more than K.
    rng = np.random.default_rng(8)
    for _ in range(1500):
        n = int(rng.integers(3, 120))
        k = int(rng.integers(1, n))
        data = _Block(rng, n, k)
        got = BestPairs(k).block(data)
        rows = np.flatnonzero(data.valid[0] & data.valid[1])
        key = sorted(
            rows,
            key=lambda r: (
                data.op_rows[0, r] + data.op_rows[1, r],
                data.row_polygon[r],
                data.samples[r],
            ),
        )[:k]
        np.testing.assert_array_equal(got.sample, data.samples[key])
        np.testing.assert_array_equal(got.op, data.op_rows[:, key].T)
        assert got.evaluated == len(rows)
