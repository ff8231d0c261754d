"""fastcluster and scipy build the same Ward dendrogram of the planner's features.

opah links with ``fastcluster.linkage_vector`` whenever fastcluster is installed (it measured
faster at every size, see benches/cluster_bench.py), else with scipy; a plan must not depend on
which. The features are those the planner clusters at its default ``keep=1000`` (2000 curves):
z-scores of [∫κ, ∫|τ|, L] of the lowest-OP curves of the paper's Example 1, which crowd
together like the kept pairs. Merge heights agree to rounding (the two libraries update the
Ward distances in different orders: observed ≤ 3e-14 absolute on heights of order 1–100), so
they are compared at 1e-12 relative; the merges and the cut exactly.
"""

from __future__ import annotations

import logging
import sys

import numpy as np
import pytest

from opah import batch_metrics, sample_shapes
from opah.errors import OpahError
from opah.objectives import op_value
from opah.paper import examples
from opah.planning.clustering import cut, default_clusters, features, linkage, standardize

pytest.importorskip("fastcluster")


@pytest.fixture(scope="module")
def z() -> np.ndarray:
    sc = examples.paper(1)
    feats, ops = [], []
    for k, p in enumerate(sc.polygons()):
        met = batch_metrics(p, sample_shapes(800, sc.shape_box, seed=k), domain="any")
        feats.append(features(met))
        ops.append(op_value(met, sc.weights, sc.chord, sc.normalize))
    best = np.argsort(np.concatenate(ops), kind="stable")[:2000]
    return standardize(np.vstack(feats)[best])


def test_same_merge_tree_and_cut(z):
    a = linkage(z, "ward", backend="scipy")
    b = linkage(z, "ward", backend="fastcluster")
    assert a.shape == b.shape == (len(z) - 1, 4)
    np.testing.assert_array_equal(np.sort(a[:, :2], axis=1), np.sort(b[:, :2], axis=1))
    np.testing.assert_array_equal(a[:, 3], b[:, 3])
    np.testing.assert_allclose(a[:, 2], b[:, 2], rtol=1e-12, atol=0)
    k = default_clusters(len(z))
    np.testing.assert_array_equal(cut(a, clusters=k), cut(b, clusters=k))
    np.testing.assert_array_equal(cut(a, clusters=5), cut(b, clusters=5))


def test_fastcluster_is_the_default_when_installed(z, caplog):
    caplog.set_level(logging.DEBUG, logger="opah.planning.clustering")
    linkage(z[:50])
    assert [r.getMessage() for r in caplog.records] == [
        "ward linkage of 50 curves with fastcluster.linkage_vector"
    ]
    caplog.clear()
    linkage(z[:50], "average")  # no vector form: scipy
    assert [r.getMessage() for r in caplog.records] == ["average linkage of 50 curves with scipy"]


def test_scipy_without_fastcluster(z, caplog, monkeypatch):
    monkeypatch.setitem(sys.modules, "fastcluster", None)  # makes `import fastcluster` fail
    caplog.set_level(logging.DEBUG, logger="opah.planning.clustering")
    linkage(z[:50])
    assert [r.getMessage() for r in caplog.records] == ["ward linkage of 50 curves with scipy"]
    with pytest.raises(OpahError) as e:
        linkage(z[:50], backend="fastcluster")
    assert str(e.value) == "backend: fastcluster is not installed"


def test_bad_backend(z):
    with pytest.raises(OpahError, match="backend: expected"):
        linkage(z[:10], backend="sklearn")
    with pytest.raises(OpahError, match="no method 'average'"):
        linkage(z[:10], "average", backend="fastcluster")
