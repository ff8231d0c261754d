"""Blocks of many polygons run as batches, and the reducers' core paths: each against what it
replaces (per-block runs, numpy), bitwise."""

from __future__ import annotations

import math

import numpy as np
import pytest
from engine_sweeps import many_polygons as _many

import opah
from opah import _core
from opah.engine import spec as spec_module
from opah.engine.histogram import LogHistogram
from opah.engine.pareto import dominated_by_any, nondominated
from opah.engine.reducers import MetricStats, ValidCounts
from opah.engine.reducers.counts import SparseCounts
from opah.engine.reducers.front import Front
from opah.engine.spec import SweepSpec
from opah.engine.stream import Stream, root_seed


@pytest.fixture(scope="module")
def many_reference():
    return opah.sweep(_many(), threads=2, block_size=64)


def test_many_polygons_run_in_batches():
    sc = _many()
    spec = SweepSpec(sc, Stream(root_seed(1), 10, sc.shape_box, block_size=64))
    assert spec.batch_blocks == 6  # 64 // 10 polygons a batch
    big = SweepSpec(sc, Stream(root_seed(1), 4000, sc.shape_box))
    assert big.batch_blocks == 1  # enough curves for λ-cells: block by block


def test_a_batched_sweep_equals_block_by_block(many_reference, monkeypatch):
    monkeypatch.setattr(spec_module.SweepSpec, "batch_blocks", property(lambda self: 1))
    alone = opah.sweep(_many(), threads=1, block_size=64)
    assert alone == many_reference
    assert alone.stats["tasks"] > many_reference.stats["tasks"]


def test_a_batched_plan_equals_block_by_block(monkeypatch):
    sc = _many(samples=20)
    got = opah.plan(sc, threads=2)
    monkeypatch.setattr(spec_module.SweepSpec, "batch_blocks", property(lambda self: 1))
    want = opah.plan(sc, threads=2)
    assert got.pair.op_sum == want.pair.op_sum
    assert got.pair.polygon == want.pair.polygon


def test_counts_of_a_batch_are_per_polygon(many_reference):
    c = many_reference.counts
    assert len(c.curves) == 12 * 11
    assert (c.curves == 20).all()
    assert (2 * c.valid_pairs <= c.valid_curves).all()


def test_sparse_counts_merge_in_any_order_and_go_dense():
    red = ValidCounts()
    rng = np.random.default_rng(3)
    parts = []
    for _ in range(30):
        k = rng.choice(40, 5, replace=False)
        parts.append(SparseCounts.of(k, rng.integers(0, 9, (3, 5)), 40))
    want = np.zeros((3, 40), np.int64)
    for p in parts:
        want[:, p.polygons] += p.counts
    for order in (range(30), reversed(range(30)), rng.permutation(30)):
        total = SparseCounts(size=40)
        for i in order:
            total = red.merge(total, parts[i])
        np.testing.assert_array_equal(total.dense(), want)
    left = red.merge(red.merge(parts[0], parts[1]), parts[2])
    right = red.merge(parts[0], red.merge(parts[1], parts[2]))
    assert left == right


@pytest.mark.parametrize("seed", range(4))
def test_core_summaries_equal_numpy(seed):
    rng = np.random.default_rng(seed)
    x = rng.lognormal(0, 4, (3, 500))
    x[0, :7] = [0.0, np.nan, np.inf, -np.inf, 5e-324, 1e300, -2.0]
    x[1, 50:60] = 0.0
    offsets = np.array([0, 0, 100, 101, 500])
    got = MetricStats.of_segments(x, offsets)
    for j in range(4):
        for c in range(3):
            v = x[c, offsets[j] : offsets[j + 1]]
            want = MetricStats.of(v)
            g = got[j][c]
            assert (g.count, g.minimum, g.maximum, g.nonfinite) == (
                want.count,
                want.minimum,
                want.maximum,
                want.nonfinite,
            )
            assert g.sum == want.sum  # math.fsum's correctly rounded sum, bit for bit
            assert g.histogram == want.histogram


def test_core_summary_sums_overflow_as_math_fsum_does():
    x = np.array([[1.7e308, 1.7e308]])
    with pytest.raises(OverflowError):
        math.fsum(x[0].tolist())
    with pytest.raises(OverflowError):
        MetricStats.of_segments(x, np.array([0, 2]))


def test_core_histogram_of_spread_values_sorts():
    x = np.array([[1e-300, 1e300, 3.0, 3.0, 1e-300]])
    (row,) = MetricStats.of_segments(x, np.array([0, 5]))
    assert row[0].histogram == LogHistogram.of(x[0])


def _numpy_archive(obj, polygon, sample, side, lo, widths, hint):
    """The ε-archive as numpy computes it: the least curve of each box under (Σ scaled, f,
    polygon, sample, side), then the non-dominated boxes; sorted by (polygon, sample, side)."""
    box = np.floor((obj - lo) / widths)
    keep = np.arange(len(obj))
    if len(hint):
        keep = keep[~dominated_by_any(hint, box)]
    scaled = ((obj - lo) / widths).sum(axis=1)
    keys = (side[keep], sample[keep], polygon[keep], *obj[keep].T[::-1], scaled[keep])
    order = keep[np.lexsort((*keys, *box[keep].T[::-1]))]
    b = box[order]
    first = np.ones(len(order), bool)
    first[1:] = (b[1:] != b[:-1]).any(axis=1)
    reps = order[first]
    kept = reps[nondominated(box[reps])]
    return kept[np.lexsort((side[kept], sample[kept], polygon[kept]))]


@pytest.mark.parametrize("seed", range(6))
def test_core_archive_equals_numpy(seed):
    rng = np.random.default_rng(seed)
    n = 3000
    obj = rng.lognormal(0, 1, (n, 4))
    obj[: n // 3] = np.round(obj[: n // 3], 1)  # ties within boxes and between curves
    polygon = rng.integers(0, 5, n)
    sample = rng.permutation(n)
    side = rng.integers(0, 2, n)
    lo = obj.min(axis=0)
    widths = np.array([0.05, 0.1, 0.02, 0.3]) * (seed + 1)
    hint = np.floor((obj[rng.choice(n, 20)] - lo) / widths) if seed % 2 else np.zeros((0, 4))
    got = _core.epsilon_archive(obj, polygon, sample, side, tuple(lo), tuple(widths), hint)
    want = _numpy_archive(obj, polygon, sample, side, lo, widths, hint)
    np.testing.assert_array_equal(got, want)
    assert len(got) < n


def test_core_archive_refuses_bad_input():
    ok = np.zeros((2, 4))
    i = np.zeros(2, np.int64)
    with pytest.raises(opah.OpahError):
        _core.epsilon_archive(ok, i, i, i, (0.0,) * 4, (0.0, 1.0, 1.0, 1.0), np.zeros((0, 4)))
    with pytest.raises(opah.OpahError):
        _core.epsilon_archive(ok + np.nan, i, i, i, (0.0,) * 4, (1.0,) * 4, np.zeros((0, 4)))
    with pytest.raises(opah.OpahError):
        _core.epsilon_archive(ok, i[:1], i, i, (0.0,) * 4, (1.0,) * 4, np.zeros((0, 4)))


def test_front_of_a_batch_names_each_curves_polygon(many_reference):
    f = many_reference.pareto
    assert isinstance(f, Front) and len(f)
    polys = _many().polygons()
    # Each archive curve's objectives are its own curve's, on its own polygon.
    for i in range(min(5, len(f))):
        met = opah.batch_metrics(polys[f.polygon[i]], f.shape[i : i + 1], domain="any")
        assert met["length"][0] == f.objectives[i, 3]
