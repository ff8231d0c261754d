"""The metric summaries against numpy: a polygon with no valid curve, the "all" total, batches
of several polygons (one polygon's blocks may share a batch), and quantiles that stay inside
[min, max]."""

from __future__ import annotations

import math

import numpy as np
import pytest
from reducer_truth import every_curve, one_polygon_blocked, spec_of

import opah
from opah.engine.block import BlockData
from opah.engine.histogram import SUB
from opah.engine.reducers import SUMMARY_METRICS, MetricStats, MetricSummary


def _check(stats: MetricStats, v: np.ndarray) -> None:
    assert stats.count == len(v) and stats.nonfinite == 0
    if not len(v):
        d = stats.as_dict()
        assert all(math.isnan(d[k]) for k in ("min", "max", "mean", "median"))
        return
    assert stats.minimum == v.min() and stats.maximum == v.max()
    assert stats.mean == pytest.approx(math.fsum(v) / len(v), rel=1e-15)
    for q in (0.05, 0.5, 0.95):
        assert stats.quantile(q) == pytest.approx(np.quantile(v, q, method="lower"), rel=1 / SUB)


@pytest.fixture
def blocked():
    sc = one_polygon_blocked()
    spec = spec_of(sc)
    return sc, spec, every_curve(sc, spec)


def test_a_polygon_without_a_valid_curve_has_empty_summaries_and_the_total_is_the_rest(blocked):
    sc, _spec, truth = blocked
    r = opah.sweep(sc, reducers=("summary",), block_size=64, threads=1)
    assert set(r.summary) == {0, 1, 2, "all"}
    for name in SUMMARY_METRICS:
        if name not in ("length", "jerk_energy", "op", "mean_abs_torsion"):
            continue
        for k in range(3):
            _check(r.summary[k][name], truth.valid_values(k, name))
        _check(
            r.summary["all"][name], np.concatenate([truth.valid_values(k, name) for k in range(3)])
        )
    assert r.summary[0]["length"] == MetricStats()


def test_a_batch_of_polygons_summarises_each_polygon_on_its_own(blocked):
    _sc, spec, truth = blocked
    red = MetricSummary()
    pairs = [(2, 4), (1, 0), (2, 1), (0, 3), (1, 5)]  # polygons 1 and 2 twice, unsorted
    got = red.block(BlockData.batch(spec, pairs))
    one_by_one = red.empty(spec)
    for k, b in pairs:
        one_by_one = red.merge(one_by_one, red.block(BlockData(spec, k, b)))
    assert red.result(spec, got) == red.result(spec, one_by_one)
    for k in (1, 2):
        rows = []
        for kk, b in pairs:
            if kk == k:
                first, n = spec.stream.block_rows(b)
                rows.append(np.arange(first, first + n))
        rows = np.concatenate(rows)
        for name in ("length", "op"):
            v = []
            for s in (0, 1):
                x = truth.op[k][s] if name == "op" else truth.metrics[k][s][name]
                v.append(x[rows][truth.valid[k][s][rows]])
            _check(got[k][name], np.concatenate(v))
    assert 0 not in got or got[0]["length"].count == 0


def test_quantiles_stay_within_the_least_and_greatest_value():
    for v in (
        np.full(7, 1.2345),
        np.array([3.0, 3.0000001]),
        np.random.default_rng(0).lognormal(size=50),
    ):
        s = MetricStats.of(v)
        for q in (0.0, 0.01, 0.5, 0.99, 1.0):
            assert v.min() <= s.quantile(q) <= v.max(), (v, q)
        assert s.quantile(0.0) == pytest.approx(v.min(), rel=1 / SUB)
        assert s.quantile(1.0) == pytest.approx(v.max(), rel=1 / SUB)
    assert MetricStats.of(np.full(3, 2.5)).as_dict()["median"] == 2.5
    assert math.isnan(MetricStats().quantile(0.5))


def test_the_result_holds_every_polygon_even_one_no_block_reached(blocked):
    _, spec, truth = blocked
    red = MetricSummary()
    got = red.result(spec, red.block(BlockData(spec, 2, 0)))
    assert set(got) == {0, 1, 2, "all"}
    for k in (0, 1):
        assert all(got[k][n] == MetricStats() for n in SUMMARY_METRICS)
    assert got["all"] == got[2]
    assert got[2]["length"].count == truth.valid[2][0][:64].sum() + truth.valid[2][1][:64].sum()
    empty = red.result(spec, red.empty(spec))
    assert all(empty[k]["op"].count == 0 for k in (0, 1, 2, "all"))


def test_a_batch_of_two_whose_last_polygon_has_no_valid_curve(blocked):
    _, spec, truth = blocked
    red = MetricSummary()
    got = red.block(BlockData.batch(spec, [(1, 0), (0, 0)]))
    assert set(got) == {0, 1}
    assert all(got[0][n] == MetricStats() for n in SUMMARY_METRICS)
    v = np.concatenate([truth.metrics[1][s]["length"][:64][truth.valid[1][s][:64]] for s in (0, 1)])
    _check(got[1]["length"], v)


def test_segment_summaries_are_each_slices_own_with_zeros_negatives_and_non_finite_values():
    rng = np.random.default_rng(9)
    x = rng.lognormal(size=(2, 40))
    x[0, 3:6] = 0.0  # a planar curve's torsion
    x[1, 7] = -2.0
    x[0, 20], x[1, 21], x[0, 22] = np.nan, np.inf, -np.inf
    offsets = np.array([0, 1, 2, 2, 10, 25, 40])  # segments of one value and an empty one
    got = MetricStats.of_segments(x, offsets)
    assert len(got) == 6 and all(len(row) == 2 for row in got)
    for j in range(6):
        for c in range(2):
            part = x[c, offsets[j] : offsets[j + 1]]
            want = MetricStats.of(part)
            assert got[j][c] == want, (j, c)
            assert got[j][c].histogram.zeros == want.histogram.zeros == (part == 0).sum()
            assert got[j][c].histogram.negatives == (part[np.isfinite(part)] < 0).sum()
            assert got[j][c].nonfinite == (~np.isfinite(part)).sum()
            assert got[j][c].count == np.isfinite(part).sum()
