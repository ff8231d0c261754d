"""The cluster stage hands its settings to the pair clustering (opah.planning.cluster): the
labels and linkage equal scipy's over the standardised features of both sides."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.cluster.hierarchy import fcluster, linkage

from opah.planning.cluster import cluster
from opah.planning.clustering import FEATURES
from opah.planning.rank import Ranked


def _ranked(k: int, seed: int = 3) -> Ranked:
    rng = np.random.default_rng(seed)
    feats = {n: rng.uniform(0.5, 2.0, k) for n in FEATURES}
    partner = {n: rng.uniform(0.5, 2.0, k) for n in FEATURES}
    return Ranked(
        polygon=np.zeros(k, np.int64),
        sample=np.arange(k),
        shape=rng.uniform(0, 1, (k, 3)),
        partner_shape=rng.uniform(0, 1, (k, 3)),
        op=rng.uniform(1, 2, k),
        partner_op=rng.uniform(1, 2, k),
        features=feats,
        partner_features=partner,
    )


def _scipy(r: Ranked, method: str):
    f = np.vstack(
        [
            np.column_stack([r.features[n] for n in FEATURES]),
            np.column_stack([r.partner_features[n] for n in FEATURES]),
        ]
    )
    z = (f - f.mean(axis=0)) / f.std(axis=0)
    return linkage(z, method)


@pytest.mark.parametrize("method", ["ward", "single", "average"])
def test_the_method_and_the_cluster_count_reach_the_clustering(method):
    r = _ranked(12)
    a, b, link = cluster(r, method=method, clusters=4)
    ref = _scipy(r, method)
    np.testing.assert_allclose(link, ref, rtol=1e-12, atol=1e-12)
    labels = fcluster(ref, 4, criterion="maxclust")
    assert len(set(np.concatenate([a, b]))) == 4
    # The same partition of the 24 curves (label numbers may differ).
    ours = np.concatenate([a, b])
    for i in range(24):
        assert set(np.flatnonzero(ours == ours[i])) == set(np.flatnonzero(labels == labels[i]))


def test_a_distance_cut_reaches_the_clustering():
    r = _ranked(12)
    ref = _scipy(r, "ward")
    # Between the 6th- and 5th-last merges: 6 clusters (the default for 24 curves is 3).
    cut = 0.5 * float(ref[-6, 2] + ref[-5, 2])
    a, b, _ = cluster(r, distance=cut)
    assert len(set(np.concatenate([a, b]))) == 6
    a2, b2, _ = cluster(r, clusters=5)
    assert len(set(np.concatenate([a2, b2]))) == 5


def test_one_pair_is_its_own_cluster():
    a, b, link = cluster(_ranked(1))
    assert a.tolist() == [1] and b.tolist() == [1]
    assert link.tolist() == [[0.0, 1.0, 0.0, 2.0]]
