"""Stage 4, cluster: hierarchical clustering of the kept curves (paper §3, Eq. 6)."""

from __future__ import annotations

import numpy as np

from . import clustering
from .rank import Ranked


def cluster(ranked: Ranked, *, method="ward", clusters=None, distance=None):
    """(labels (K,), partner labels (K,), linkage (2K − 1, 4)); see opah.planning.clustering."""
    if len(ranked) == 1:
        # A single valid pair: nothing to cluster, the pair is its own cluster.
        return np.array([1]), np.array([1]), np.array([[0.0, 1.0, 0.0, 2.0]])
    return clustering.pair_clusters(
        ranked.features,
        ranked.partner_features,
        method=method,
        clusters=clusters,
        distance=distance,
    )
