"""opah.planning.clustering and opah.objectives function by function, against scipy and the definitions.

The planner-level pin (tests/planning/test_clustering_pinned.py) covers the default path: Ward, the
√K cut, the chosen pair. These cover what a plan with defaults never reaches: the distance
cut, the error messages a user reads, the dispatch to fastcluster (used whenever it is installed), a
constant feature column, and OP's normalisations. Each one was added for a mutant that
`make mutate` reported as surviving.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.cluster import hierarchy
from scipy.stats import zscore

from opah import OpahError
from opah.objectives import TERMS, objective_terms, op_value
from opah.planning import clustering


def _points(n, seed=0):
    # Three columns of very different spread, so that the z-scoring matters.
    rng = np.random.default_rng(seed)
    return rng.normal(size=(n, 3)) * np.array([1.0, 30.0, 0.01]) + np.array([5.0, -2.0, 1e3])


def _metrics(f):
    return dict(zip(clustering.FEATURES, f.T, strict=True))


def test_features_are_curvature_torsion_length_columns_as_floats():
    m = {"length": [3, 4], "mean_abs_torsion": [5, 6], "mean_curvature": [1, 2], "jerk": [9, 9]}
    f = clustering.features(m)
    assert f.dtype == np.float64
    np.testing.assert_array_equal(f, [[1.0, 5.0, 3.0], [2.0, 6.0, 4.0]])


def test_standardize_is_scipys_zscore_and_a_constant_column_becomes_zero():
    f = _points(30)
    np.testing.assert_allclose(clustering.standardize(f), zscore(f, axis=0), rtol=1e-12)
    f[:, 1] = 7.25
    z = clustering.standardize(f)
    np.testing.assert_array_equal(z[:, 1], 0.0)
    np.testing.assert_allclose(z[:, [0, 2]], zscore(f[:, [0, 2]], axis=0), rtol=1e-12)


@pytest.mark.parametrize("method", clustering.METHODS)
def test_linkage_is_scipys_for_every_method(method):
    z = clustering.standardize(_points(25))
    want = hierarchy.linkage(z, method=method)
    np.testing.assert_array_equal(clustering.linkage(z, method, backend="scipy"), want)
    # The default (fastcluster for its vector methods, when installed): the same merges,
    # heights to rounding (fastcluster updates the distances in another order).
    got = clustering.linkage(z, method)
    np.testing.assert_array_equal(got[:, [0, 1, 3]], want[:, [0, 1, 3]])
    np.testing.assert_allclose(got[:, 2], want[:, 2], rtol=1e-12)


def test_linkage_of_two_curves_and_its_errors():
    z = np.array([[0.0, 0.0, 0.0], [3.0, 4.0, 0.0]])
    np.testing.assert_allclose(clustering.linkage(z), [[0.0, 1.0, 5.0, 2.0]])
    with pytest.raises(OpahError) as e:
        clustering.linkage(z[:1])
    assert str(e.value) == "clustering needs at least 2 curves"
    with pytest.raises(OpahError) as e:
        clustering.linkage(z, "wards")
    assert str(e.value) == f"method: expected one of {clustering.METHODS}, got 'wards'"


def test_the_fastcluster_branch_for_its_methods(monkeypatch):
    """At any size, the methods fastcluster's linkage_vector has go to it and the rest to
    scipy; ``backend="scipy"`` sends everything to scipy. The backends are replaced by
    recorders, so this runs at large sizes in no time."""
    fastcluster = pytest.importorskip("fastcluster")
    calls = []
    monkeypatch.setattr(
        fastcluster, "linkage_vector", lambda z, method: calls.append(("fast", len(z), method))
    )
    monkeypatch.setattr(
        hierarchy, "linkage", lambda z, method: calls.append(("scipy", len(z), method))
    )
    for method in clustering.METHODS:
        for n in (2, 2000, 20001):
            clustering.linkage(np.zeros((n, 3)), method)
        clustering.linkage(np.zeros((7, 3)), method, backend="scipy")
    vector = {"ward", "centroid", "median", "single"}
    want = []
    for method in clustering.METHODS:
        side = "fast" if method in vector else "scipy"
        want += [(side, n, method) for n in (2, 2000, 20001)] + [("scipy", 7, method)]
    assert calls == want


@pytest.mark.parametrize("method", ["ward", "centroid", "median", "single"])
def test_fastcluster_gives_scipys_merges(method):
    """The claim that makes the branch safe: the same merges and heights as scipy."""
    pytest.importorskip("fastcluster")
    z = clustering.standardize(_points(60, seed=1))
    want = hierarchy.linkage(z, method=method)
    got = clustering.linkage(z, method)  # fastcluster's, as it is installed
    np.testing.assert_array_equal(got[:, [0, 1, 3]], want[:, [0, 1, 3]])
    np.testing.assert_allclose(got[:, 2], want[:, 2], rtol=1e-12)


@pytest.mark.parametrize(("n", "k"), [(2, 2), (3, 2), (8, 2), (13, 3), (50, 5), (200, 10)])
def test_default_clusters_is_the_root_of_half_the_curves(n, k):
    # √(n/2) rounded to the nearest integer (13 → √6.5 = 2.55 → 3), at least 2.
    assert clustering.default_clusters(n) == k == max(2, math.floor(math.sqrt(n / 2) + 0.5))


def test_cut_by_distance_is_scipys_fcluster():
    link = hierarchy.linkage(clustering.standardize(_points(40)), method="ward")
    for d in (0.5, 2.0, float(np.median(link[:, 2])), 1e9):
        want = hierarchy.fcluster(link, t=d, criterion="distance")
        np.testing.assert_array_equal(clustering.cut(link, distance=d), want)
    assert len(set(clustering.cut(link, distance=1e9))) == 1


@pytest.mark.parametrize("d", [0.0, -1.0, math.nan, math.inf, -math.inf])
def test_cut_by_distance_refuses_a_non_positive_or_non_finite_distance(d):
    link = hierarchy.linkage(_points(6), method="ward")
    with pytest.raises(OpahError) as e:
        clustering.cut(link, distance=d)
    assert str(e.value) == f"distance: must be a finite number > 0, got {d}"


def test_cut_by_clusters_and_its_errors():
    link = hierarchy.linkage(clustering.standardize(_points(40)), method="ward")
    for k in (1, 2, 7, 39):
        want = hierarchy.fcluster(link, t=k, criterion="maxclust")
        np.testing.assert_array_equal(clustering.cut(link, clusters=k), want)
    default = hierarchy.fcluster(link, t=clustering.default_clusters(40), criterion="maxclust")
    np.testing.assert_array_equal(clustering.cut(link), default)
    with pytest.raises(OpahError) as e:
        clustering.cut(link, clusters=2, distance=1.0)
    assert str(e.value) == "cut: give clusters or distance, not both"
    with pytest.raises(OpahError) as e:
        clustering.cut(link, clusters=0)
    assert str(e.value) == "clusters: must be ≥ 1, got 0"
    with pytest.raises(OpahError) as e:
        clustering.cut(link, clusters=40)
    assert str(e.value) == (
        "clusters: 40 clusters of 40 clustered curves would put every curve in a "
        "cluster of its own; use at most 39 (or keep more pairs)"
    )


def test_pair_clusters_splits_the_labels_of_the_stacked_curves():
    fa, fb = _points(12, seed=2), _points(12, seed=3)
    f = np.vstack([fa, fb])
    link = hierarchy.linkage(zscore(f, axis=0), method="average")
    want = hierarchy.fcluster(link, t=1.5, criterion="distance")
    la, lb, got = clustering.pair_clusters(
        _metrics(fa), _metrics(fb), method="average", distance=1.5
    )
    np.testing.assert_allclose(got, link, rtol=1e-12)
    np.testing.assert_array_equal(la, want[:12])
    np.testing.assert_array_equal(lb, want[12:])
    la, lb, _ = clustering.pair_clusters(_metrics(fa), _metrics(fb), clusters=4)
    want = hierarchy.fcluster(
        hierarchy.linkage(zscore(f, axis=0), method="ward"), t=4, criterion="maxclust"
    )
    np.testing.assert_array_equal(np.concatenate([la, lb]), want)


def _raw(s):
    rng = np.random.default_rng(4)
    names = ("jerk_energy", "curvature_energy", "distance_objective", "length")
    return {k: rng.uniform(0.5, 2.0, size=s) for k in names}


def test_objective_terms_in_order_raw_and_chord_normalised():
    m = _raw(5)
    raw = np.stack(
        [m["jerk_energy"], m["curvature_energy"], m["distance_objective"], m["length"]], axis=1
    )
    assert TERMS == ("jerk", "curvature", "distance", "length")
    np.testing.assert_array_equal(objective_terms(m, 3.0, "none"), raw)
    # Dimensionless with the chord D: O_J/D², O_κ·D², O_d/D, O_L/D.
    want = raw * np.array([1 / 9, 9.0, 1 / 3, 1 / 3])
    np.testing.assert_allclose(objective_terms(m, 3.0), want, rtol=1e-15)
    with pytest.raises(ValueError) as e:
        objective_terms(m, 3.0, "unit")
    assert str(e.value) == "normalize: expected 'chord' or 'none', got 'unit'"


def test_op_value_weights_the_terms_and_is_a_float_for_one_curve():
    m = _raw(4)
    w = [0.1, 0.2, 0.3, 0.4]
    np.testing.assert_allclose(op_value(m, w, 2.0), objective_terms(m, 2.0) @ w, rtol=1e-15)
    one = {k: v[1] for k, v in m.items()}
    op = op_value(one, w, 2.0, "none")
    assert type(op) is float
    assert op == pytest.approx(sum(wi * one[k] for wi, k in zip(w, one, strict=True)))


# -- the planning stages around the clustering: cluster (stage 4) and choose (stage 5) -------


def _ranked(n, seed=5):
    from opah.planning.rank import Ranked

    rng = np.random.default_rng(seed)
    fa, fb = _points(n, seed), _points(n, seed + 1)
    return Ranked(
        polygon=np.arange(n) % 3,
        sample=np.arange(n),
        shape=rng.uniform(-1, 1, (n, 3)),
        partner_shape=rng.uniform(-1, 1, (n, 3)),
        op=np.sort(rng.uniform(1, 2, n)),
        partner_op=np.sort(rng.uniform(1, 2, n)),
        features=_metrics(fa),
        partner_features=_metrics(fb),
    ), np.vstack([fa, fb])


def test_cluster_stage_is_ward_at_the_default_cut_and_one_pair_is_its_own_cluster():
    from opah.planning.cluster import cluster

    for n in (2, 9):
        ranked, f = _ranked(n)
        la, lb, link = cluster(ranked)  # the defaults: Ward, √(2n/2) clusters
        want = hierarchy.linkage(zscore(f, axis=0), method="ward")
        np.testing.assert_allclose(link, want, rtol=1e-12)
        labels = hierarchy.fcluster(
            want, t=clustering.default_clusters(2 * n), criterion="maxclust"
        )
        np.testing.assert_array_equal(np.concatenate([la, lb]), labels)
    ranked, _ = _ranked(1)
    la, lb, link = cluster(ranked)
    np.testing.assert_array_equal(la, [1])
    np.testing.assert_array_equal(lb, [1])
    np.testing.assert_array_equal(link, [[0.0, 1.0, 0.0, 2.0]])


def test_choose_takes_the_first_sharing_row_or_the_row_asked_for():
    import opah
    from opah.planning.candidates import Candidates
    from opah.planning.choose import choose

    sc = opah.examples.paper(1)
    # λ outside the default (non-negative) domain: the pair's curves are built with "any".
    shape = np.array([[-1.5, 0.5, 2.0], [0.25, -0.75, 1.0], [1.0, 1.0, -1.0]])
    table = Candidates(
        polygon=np.array([4, 2, 7]),
        shape=shape,
        partner_shape=-shape,
        op=np.array([1.0, 2.0, 3.0]),
        partner_op=np.array([1.5, 2.5, 3.5]),
        clearance=np.array([0.6, 0.7, 0.8]),
        partner_clearance=np.array([0.9, 1.0, 1.1]),
        is_candidate=np.array([False, True, True]),
    )
    polys = sc.polygons()
    for row, i in ((None, 1), (2, 2), (0, 0)):
        p = choose(sc, table, row)
        assert p.polygon == table.polygon[i]
        np.testing.assert_array_equal(p.curve.control_points, polys[table.polygon[i]])
        assert p.curve.shape == tuple(shape[i]) and p.partner.shape == tuple(-shape[i])
        assert (p.op, p.partner_op) == (table.op[i], table.partner_op[i])
        assert (p.clearance, p.partner_clearance) == (
            table.clearance[i],
            table.partner_clearance[i],
        )
        assert type(p.clearance) is float and type(p.partner_clearance) is float
    assert choose(sc, table.replace(is_candidate=np.zeros(3, bool))) is None


def test_choose_builds_curves_whose_lambda_lies_outside_the_default_domain():
    """The chosen row's own curve (not only its partner) may have λ1 > 1: built with "any"."""
    import opah
    from opah.planning.candidates import Candidates
    from opah.planning.choose import choose

    sc = opah.examples.paper(1)
    shape = np.array([[1.5, 0.5, 2.0]])
    table = Candidates(
        polygon=np.array([0]),
        shape=shape,
        partner_shape=np.array([[0.5, 0.5, 0.5]]),
        op=np.array([1.0]),
        partner_op=np.array([1.5]),
        clearance=np.array([0.6]),
        partner_clearance=np.array([0.9]),
        is_candidate=np.array([True]),
    )
    p = choose(sc, table)
    assert p.curve.shape == (1.5, 0.5, 2.0)
