"""The counts reducer against counts made with numpy: blocks, batches of blocks (a polygon's
blocks may share a batch), sparse partials given in any order with repeated polygons, and
every way two partials can merge (sparse, dense, empty)."""

from __future__ import annotations

import numpy as np
import pytest
from reducer_truth import every_curve, scenario, spec_of

from opah.engine.block import BlockData
from opah.engine.reducers import Counts, ValidCounts
from opah.engine.reducers.counts import SparseCounts


@pytest.fixture
def sweep():
    sc = scenario()
    spec = spec_of(sc)
    return sc, spec, every_curve(sc, spec)


def _want(spec, truth, blocks) -> np.ndarray:
    """(3, m) curves, valid curves and valid pairs of ``blocks``, from the whole-stream check."""
    out = np.zeros((3, spec.n_polygons), np.int64)
    for k, b in blocks:
        first, n = spec.stream.block_rows(b)
        rows = slice(first, first + n)
        va, vb = truth.valid[k][0][rows], truth.valid[k][1][rows]
        out[:, k] += [2 * n, va.sum() + vb.sum(), (va & vb).sum()]
    return out


def test_a_batch_counts_each_polygon_even_when_its_blocks_share_the_batch(sweep):
    _sc, spec, truth = sweep
    red = ValidCounts()
    pairs = [(2, 3), (0, 1), (0, 2), (2, 9), (1, 0)]  # polygon 0 and 2 twice, unsorted
    got = red.block(BlockData.batch(spec, pairs))
    np.testing.assert_array_equal(got.dense(), _want(spec, truth, pairs))
    assert got.dense().dtype == np.int64
    # The same as block by block, merged.
    total = red.empty(spec)
    for k, b in pairs:
        total = red.merge(total, red.block(BlockData(spec, k, b)))
    assert total == got
    res = red.result(spec, got)
    assert isinstance(res, Counts)
    np.testing.assert_array_equal(res.valid_pairs, _want(spec, truth, pairs)[2])


def test_a_whole_sweeps_counts_are_the_numpy_counts(sweep):
    _sc, spec, truth = sweep
    red = ValidCounts()
    total = red.empty(spec)
    for k, b in spec.blocks()[::-1]:
        total = red.merge(red.block(BlockData(spec, k, b)), total)
    res = red.result(spec, total)
    want = _want(spec, truth, spec.blocks())
    np.testing.assert_array_equal([res.curves, res.valid_curves, res.valid_pairs], want)
    assert want[1].sum() > want[2].sum() > 0 and (want[1] < want[0]).all()


def test_sparse_counts_sum_the_columns_of_a_repeated_polygon_in_any_order():
    rng = np.random.default_rng(4)
    for n in (1, 2, 3, 7, 30):
        for repeats in (False, True):
            polygons = rng.choice(40, n, replace=repeats)
            counts = rng.integers(0, 50, (3, n))
            got = SparseCounts.of(polygons.tolist(), counts, 40)
            want = np.zeros((3, 40), np.int64)
            np.add.at(want, (slice(None), polygons), counts)
            np.testing.assert_array_equal(got.dense(), want)
            # A partial holds each polygon once, ascending, with its own counts.
            assert got.polygons is not None
            np.testing.assert_array_equal(got.polygons, np.unique(polygons))
            np.testing.assert_array_equal(got.counts, want[:, np.unique(polygons)])
    two = SparseCounts.of([5, 5], np.array([[1, 2], [3, 4], [5, 6]]), 8)
    np.testing.assert_array_equal(two.polygons, [5])
    np.testing.assert_array_equal(two.counts, [[3], [7], [11]])


def test_every_kind_of_merge_adds_the_counts():
    red = ValidCounts()
    rng = np.random.default_rng(5)
    size = 40

    def sparse(n):
        k = rng.choice(size, n, replace=False)
        return SparseCounts.of(k, rng.integers(0, 9, (3, n)), size)

    def dense(p):
        return SparseCounts(None, p.dense(), size)

    empty = SparseCounts(size=size)
    cases = []
    for a, b in [(sparse(3), sparse(2)), (sparse(3), sparse(3)), (sparse(2), sparse(4))]:
        cases += [
            (a, b),
            (dense(a), b),
            (a, dense(b)),
            (dense(a), dense(b)),
            (empty, a),
            (b, empty),
        ]
    cases += [(sparse(5), sparse(5))]  # 10 polygons of 40: at least an eighth, dense
    for a, b in cases:
        want = a.dense() + b.dense()
        for x, y in ((a, b), (b, a)):
            got = red.merge(x, y)
            np.testing.assert_array_equal(got.dense(), want)
            assert got.size == size and got.dense().dtype == np.int64
        # Merging never writes into its inputs.
        np.testing.assert_array_equal(a.dense() + b.dense(), want)
    # The merge goes dense once the union holds an eighth of the polygons.
    a = SparseCounts.of(np.arange(3), np.ones((3, 3), np.int64), size)
    b = SparseCounts.of(np.arange(3, 5), np.ones((3, 2), np.int64), size)
    assert red.merge(a, b).polygons is None  # 5 of 40
    c = SparseCounts.of(np.arange(3, 4), np.ones((3, 1), np.int64), size)
    assert red.merge(a, c).polygons is not None  # 4 of 40


def test_the_empty_partial_is_every_polygon_at_zero(sweep):
    _, spec, _ = sweep
    red = ValidCounts()
    res = red.result(spec, red.empty(spec))
    for v in (res.curves, res.valid_curves, res.valid_pairs):
        np.testing.assert_array_equal(v, np.zeros(spec.n_polygons, np.int64))


def test_sparse_counts_are_equal_only_with_the_same_size_and_counts():
    a = SparseCounts.of([1, 3], np.array([[1, 2], [3, 4], [5, 6]]), 6)
    same = SparseCounts(None, a.dense(), 6)
    assert a == same
    other = SparseCounts.of([1, 3], np.array([[1, 2], [3, 4], [5, 7]]), 6)
    assert a != other
    assert a != SparseCounts.of([1, 3], np.array([[1, 2], [3, 4], [5, 6]]), 7)
    assert Counts(*a.dense()) == Counts(*same.dense())
    for i in range(3):
        d = a.dense().copy()
        d[i, 3] += 1
        assert Counts(*a.dense()) != Counts(*d), i


def test_two_sparse_partials_that_share_polygons_add_their_counts():
    # Few polygons of many: the merge stays sparse (a sorted union) and adds shared ones.
    red = ValidCounts()
    a = SparseCounts.of([3, 1, 2], np.array([[1, 2, 3], [4, 5, 6], [7, 8, 9]]), 100)
    b = SparseCounts.of([4, 2, 3], np.array([[10, 20, 30], [40, 50, 60], [70, 80, 90]]), 100)
    for x, y in ((a, b), (b, a)):
        got = red.merge(x, y)
        assert got.size == 100 and got.polygons is not None
        np.testing.assert_array_equal(got.polygons, [1, 2, 3, 4])
        np.testing.assert_array_equal(
            got.counts, [[2, 23, 31, 10], [5, 56, 64, 40], [8, 89, 97, 70]]
        )
        np.testing.assert_array_equal(got.dense(), a.dense() + b.dense())
