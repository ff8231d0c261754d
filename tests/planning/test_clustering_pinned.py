"""The clustering stage of OPA-H ("H"), pinned against an independent computation.

From the public result of :func:`opah.plan` only (the kept pairs' λ), every curve's feature
vector F = [∫κ du, ∫|τ| du, L] (paper Eq. 6) is recomputed from the numpy reference's
definitions (:class:`opah.curve.reference.ReferenceCurve`: κ, τ and ||r'|| from the polynomial
coefficients) by a composite 5-point Gauss–Legendre rule on 4096 panels (no error control
shared with the core's adaptive Gauss–Kronrod);
the features are z-scored per column; scipy's Ward linkage, its cut at the default number of
clusters (√K for K kept pairs) and the first pair (by OP_sum) whose two curves share a cluster
must be exactly what the planner reports. So a planner that links with "average", skips the
z-scoring, scales a column by another's spread, or uses curvature in place of torsion fails
here (each of those mutations was applied and seen to fail these tests).

Tolerances: the composite rule's error is ≤ 1e-9 relative on the smooth integrands and about
h² ≈ 1e-7 on |τ| at its kinks; merge heights are compared at 1e-5 relative and the merge
order exactly — the test checks that no two merge heights lie within 1e-5 of each other, so
the order is not decided by a near-tie.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.cluster import hierarchy

import opah
from opah.curve.reference import ReferenceCurve

K = 40


@pytest.fixture(scope="module")
def planned():
    sc = opah.examples.paper(1)
    res = opah.plan(sc, samples=150, seed=3, keep=K)
    assert res.ok and len(res.candidates["op_sum"]) == K
    polys = sc.polygons()
    c = res.candidates
    curves = [
        ReferenceCurve(polys[k], lam)
        for shapes in (c["shape"], c["partner_shape"])
        for k, lam in zip(c["polygon"], shapes, strict=True)
    ]
    x, w = np.polynomial.legendre.leggauss(5)
    edges = np.linspace(0.0, 1.0, 4097)
    h = np.diff(edges)[:, None]
    t = (edges[:-1, None] + 0.5 * h * (x + 1.0)).ravel()
    wt = (0.5 * h * w).ravel()

    def features(r):
        speed = np.linalg.norm(r.derivative(t, 1), axis=1)
        return [wt @ r.curvature(t), wt @ np.abs(r.torsion(t)), wt @ speed]

    feats = np.array([features(r) for r in curves])
    return sc, res, curves, feats


def _zscore(f):
    sd = f.std(axis=0)
    return (f - f.mean(axis=0)) / np.where(sd > 0, sd, 1.0)


def test_linkage_is_ward_on_zscored_reference_features(planned):
    _, res, _, feats = planned
    sd = feats.std(axis=0)
    assert sd.max() / sd.min() > 3  # columns of different spread: a mis-scaling shows
    want = hierarchy.linkage(_zscore(feats), method="ward")
    got = np.asarray(res.linkage)
    assert got.shape == want.shape == (2 * K - 1, 4)
    heights = np.sort(want[:, 2])
    assert np.min(np.diff(heights) / heights[1:]) > 1e-5  # no near-ties
    np.testing.assert_array_equal(got[:, :2], want[:, :2])
    np.testing.assert_array_equal(got[:, 3], want[:, 3])
    np.testing.assert_allclose(got[:, 2], want[:, 2], rtol=1e-5)


def test_cut_and_chosen_pair(planned):
    _, res, _, feats = planned
    link = hierarchy.linkage(_zscore(feats), method="ward")
    k = max(2, round(math.sqrt(K)))  # the documented default: √K clusters for K pairs
    labels = hierarchy.fcluster(link, t=k, criterion="maxclust")
    c = res.candidates
    np.testing.assert_array_equal(c["cluster"], labels[:K])
    np.testing.assert_array_equal(c["partner_cluster"], labels[K:])
    share = labels[:K] == labels[K:]
    np.testing.assert_array_equal(c["is_candidate"], share)
    # Rows are in OP_sum order; the first sharing pair is the chosen one (paper Eq. 8).
    assert np.all(np.diff(c["op_sum"]) >= 0)
    i = int(np.flatnonzero(share)[0])
    assert res.pair.polygon == c["polygon"][i]
    np.testing.assert_array_equal(res.pair.curve.shape, c["shape"][i])
    np.testing.assert_array_equal(res.pair.partner.shape, c["partner_shape"][i])


def test_kept_lengths_and_op_match_the_reference(planned):
    sc, res, curves, feats = planned
    c = res.candidates
    np.testing.assert_allclose(c["length"], feats[:K, 2], rtol=1e-10)
    np.testing.assert_allclose(c["partner_length"], feats[K:, 2], rtol=1e-10)
    # OP (Eq. 7) from the reference metrics, chord-normalised: jerk D⁻², κ² D², d/D, L/D.
    D = sc.chord
    w = np.asarray(sc.weights)
    for row in (0, K // 2, K - 1):
        r = curves[row]
        terms = np.array(
            [
                r.jerk_energy() / D**2,
                r.curvature_energy() * D**2,
                r.distance_objective() / D,
                r.length() / D,
            ]
        )
        assert c["op"][row] == pytest.approx(float(w @ terms), rel=1e-7)


@pytest.mark.parametrize(
    ("option", "cut"),
    [
        ({"method": "average", "clusters": 5}, {"t": 5, "criterion": "maxclust"}),
        ({"method": "complete", "distance": 2.0}, {"t": 2.0, "criterion": "distance"}),
    ],
)
def test_plan_passes_method_and_cut_to_the_cluster_stage(planned, option, cut):
    """``plan(method=, clusters=, distance=)`` reach the cluster stage: the same kept pairs,
    linked and cut as asked, give scipy's labels on the reference features."""
    sc, res, _, feats = planned
    other = opah.plan(sc, samples=150, seed=3, keep=K, **option)
    c = other.candidates
    np.testing.assert_array_equal(c["shape"], res.candidates["shape"])  # same kept set
    link = hierarchy.linkage(_zscore(feats), method=option["method"])
    np.testing.assert_array_equal(np.asarray(other.linkage)[:, :2], link[:, :2])
    labels = hierarchy.fcluster(link, **cut)
    np.testing.assert_array_equal(c["cluster"], labels[:K])
    np.testing.assert_array_equal(c["partner_cluster"], labels[K:])
    # And the cut differs from the default Ward one, so the assertion above has teeth.
    assert not np.array_equal(c["cluster"], res.candidates["cluster"])
