"""What a sweep's reducers report beyond the brute-force comparisons of test_sweep.py: the
curves drawn per polygon, the non-finite values a metric summary leaves out, and the
summary's dictionary form, each against numpy."""

from __future__ import annotations

import math

import numpy as np
import pytest

import opah
from opah.engine.histogram import SUB
from opah.engine.reducers.summary import MetricStats
from opah.paper.examples import paper


@pytest.mark.parametrize("samples", [50, 333])
def test_every_polygon_counts_both_curves_of_every_sample(samples):
    sc = paper(1)
    r = opah.sweep(sc, samples, threads=1)
    n = len(sc.polygons())
    np.testing.assert_array_equal(r.counts.curves, np.full(n, 2 * samples))
    assert r.curves == 2 * samples * n
    assert r.counts.curves.dtype == np.int64
    assert np.all(r.counts.valid_curves <= r.counts.curves)


def test_a_summary_leaves_out_and_counts_the_non_finite_values():
    rng = np.random.default_rng(0)
    a = rng.lognormal(size=500)
    b = np.concatenate([rng.lognormal(size=300), [np.nan, np.inf, -np.inf]])
    sa, sb = MetricStats.of(a), MetricStats.of(b)
    assert (sa.nonfinite, sb.nonfinite) == (0, 3)
    assert MetricStats.of(np.array([np.nan, np.inf])).nonfinite == 2
    assert MetricStats.of(np.array([np.nan, np.inf])).count == 0
    both = sa.merge(sb)
    finite = np.concatenate([a, b[np.isfinite(b)]])
    assert both.nonfinite == 3 and both.count == len(finite) == 800
    assert both == MetricStats.of(np.concatenate([a, b]))
    assert both.minimum == finite.min() and both.maximum == finite.max()
    assert both.mean == pytest.approx(math.fsum(finite) / len(finite), rel=1e-15)


def test_the_summary_as_a_dict_names_its_statistics():
    v = np.random.default_rng(1).lognormal(size=1000)
    d = MetricStats.of(v).as_dict()
    assert list(d) == ["count", "min", "max", "mean", "p05", "median", "p95"]
    assert d["count"] == 1000 and d["min"] == v.min() and d["max"] == v.max()
    assert d["mean"] == pytest.approx(math.fsum(v) / len(v), rel=1e-15)
    for key, q in (("p05", 0.05), ("median", 0.5), ("p95", 0.95)):
        assert d[key] == pytest.approx(np.quantile(v, q, method="lower"), rel=1.0 / SUB)
    empty = MetricStats().as_dict()
    assert empty["count"] == 0
    assert all(math.isnan(empty[k]) for k in ("min", "max", "mean", "p05", "median", "p95"))


def test_fronts_and_pair_tables_are_equal_only_when_every_field_is():
    # The determinism tests compare results with ==: an equality that ignores a field would
    # let a change of the result through.
    from opah.engine.reducers.best import PairTable
    from opah.engine.reducers.front import Front

    rng = np.random.default_rng(2)
    n = 5
    f = Front(
        np.arange(n, dtype=np.int64),
        np.arange(n, dtype=np.int64) * 3,
        np.zeros(n, np.int64),
        rng.uniform(size=(n, 4)),
        rng.uniform(size=(n, 3)),
    )
    same = Front(
        f.polygon.copy(), f.sample.copy(), f.side.copy(), f.objectives.copy(), f.shape.copy()
    )
    assert f == same and not (f != same)
    for field in ("polygon", "sample", "side", "objectives", "shape"):
        other = Front(**{k: getattr(f, k).copy() for k in Front._FIELDS})
        getattr(other, field)[2] += 1
        assert f != other, field
    assert f != Front(**{k: getattr(f, k) for k in Front._FIELDS}, widths=np.ones(4))
    a = Front(**{k: getattr(f, k) for k in Front._FIELDS}, widths=np.ones(4))
    assert a == Front(**{k: getattr(f, k) for k in Front._FIELDS}, widths=np.ones(4))
    assert a != Front(**{k: getattr(f, k) for k in Front._FIELDS}, widths=np.full(4, 2.0))
    assert a.take([0, 2]) == Front(*(getattr(a, k)[[0, 2]] for k in Front._FIELDS))
    assert Front.concat(f.take([0, 1]), f.take([2, 3, 4])) == f
    assert f.take(rng.permutation(n)).canonical() == f

    t = PairTable(
        np.arange(n, dtype=np.int64),
        np.arange(n, dtype=np.int64),
        rng.uniform(size=(n, 2, 3)),
        rng.uniform(size=(n, 2, 6)),
        rng.uniform(size=(n, 2)),
        evaluated=7,
    )
    for field in ("polygon", "sample", "shape", "metrics", "op"):
        other = t.take(np.arange(n))
        setattr(other, field, getattr(t, field).copy())
        getattr(other, field)[1] += 1
        assert t != other, field
    # The work done is not part of the result.
    assert t == PairTable(t.polygon, t.sample, t.shape, t.metrics, t.op, evaluated=3)
