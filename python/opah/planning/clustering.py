"""Hierarchical clustering of candidate curves into pairs (paper §3, docs/design.md §2 steps 4–5).

Each curve gets the feature vector F = [∫κ du, ∫|τ| du, L] (paper Eq. 6), standardised to
z-scores so no feature dominates by its units. Agglomerative clustering (Ward by default)
builds the dendrogram; a cut gives flat clusters; a pair (r_i, r_i*) is a *pair candidate*
when both curves fall in the same cluster.

For Ward (and centroid, median, single) linkage, ``fastcluster.linkage_vector`` is used
whenever fastcluster is installed (the ``fast`` extra), else scipy's ``linkage``.
``benches/cluster_bench.py`` measured it 3–3.5× faster than scipy at 500 curves, 4–7× at the
default 2000 (K = 1000 pairs), 11× at 5000 and 13× at 20000 (two runs on a loaded 2-core
machine), with O(n) memory instead of scipy's n²/2 distances, and the same merge tree: the same pairs merged in the same order, heights equal to
~1e-14, hence the same cut (``tests/planning/test_clustering_backends.py`` checks it). Features that tie
exactly (duplicate curves) are the exception: each library's tie-break gives a valid Ward tree,
and the two can differ. The planner keeps only the best K pairs for clustering, so n stays in
the thousands.
"""

from __future__ import annotations

import logging
import math

import numpy as np

from ..errors import OpahError

log = logging.getLogger(__name__)

# scipy.cluster is imported where it is used: it (and the scipy.spatial it loads) is most of
# the import time of the command line, and `opah --help` or `opah check` never cluster.

METHODS = ("ward", "average", "complete", "single", "centroid", "median", "weighted")
#: The methods fastcluster computes from the feature vectors without a distance matrix.
VECTOR_METHODS = ("ward", "centroid", "median", "single")
FEATURES = ("mean_curvature", "mean_abs_torsion", "length")


def features(metrics) -> np.ndarray:
    """(n, 3) F = [∫κ du, ∫|τ| du, L] from a mapping of metric arrays."""
    return np.stack([np.asarray(metrics[k], dtype=float) for k in FEATURES], axis=1)


def standardize(f: np.ndarray) -> np.ndarray:
    """Column z-scores; a constant column becomes 0 (it carries no information)."""
    mu = f.mean(axis=0)
    sd = f.std(axis=0)
    sd = np.where(sd > 0, sd, 1.0)
    return (f - mu) / sd


def linkage(z: np.ndarray, method: str = "ward", backend: str | None = None) -> np.ndarray:
    """The (n − 1, 4) linkage matrix of the rows of ``z`` (n, d) (scipy's format).

    ``backend``: "fastcluster" or "scipy"; default fastcluster's ``linkage_vector`` for the
    :data:`VECTOR_METHODS` when it is installed, else scipy (see the module doc).
    """
    if method not in METHODS:
        raise OpahError(f"method: expected one of {METHODS}, got {method!r}")
    if backend not in (None, "fastcluster", "scipy"):
        raise OpahError(f"backend: expected 'fastcluster' or 'scipy', got {backend!r}")
    if len(z) < 2:
        raise OpahError("clustering needs at least 2 curves")
    if backend != "scipy" and method in VECTOR_METHODS:
        try:
            import fastcluster
        except ImportError:
            if backend == "fastcluster":
                raise OpahError("backend: fastcluster is not installed") from None
        else:
            log.debug("%s linkage of %d curves with fastcluster.linkage_vector", method, len(z))
            return fastcluster.linkage_vector(z, method=method)
    elif backend == "fastcluster":
        raise OpahError(f"backend: fastcluster's vector linkage has no method {method!r}")
    log.debug("%s linkage of %d curves with scipy", method, len(z))
    from scipy.cluster import hierarchy

    return hierarchy.linkage(z, method=method)


def default_clusters(n_curves: int) -> int:
    """The default cut: k ≈ √(n/2) clusters, the usual rule of thumb, at least 2."""
    return max(2, round(math.sqrt(n_curves / 2)))


def cut(link: np.ndarray, clusters: int | None = None, distance: float | None = None) -> np.ndarray:
    """Flat cluster labels (n,) from a linkage: ``clusters`` (max number) or ``distance``."""
    from scipy.cluster import hierarchy

    if clusters is not None and distance is not None:
        raise OpahError("cut: give clusters or distance, not both")
    if distance is not None:
        if not (math.isfinite(distance) and distance > 0):
            raise OpahError(f"distance: must be a finite number > 0, got {distance}")
        return hierarchy.fcluster(link, t=distance, criterion="distance")
    n = len(link) + 1
    k = default_clusters(n) if clusters is None else int(clusters)
    if k < 1:
        raise OpahError(f"clusters: must be ≥ 1, got {clusters}")
    if k >= n:
        # Every curve would be its own cluster, so no pair could share one: say so rather
        # than report the scenario infeasible.
        raise OpahError(
            f"clusters: {k} clusters of {n} clustered curves would put every curve in a "
            f"cluster of its own; use at most {n - 1} (or keep more pairs)"
        )
    return hierarchy.fcluster(link, t=k, criterion="maxclust")


def pair_clusters(metrics_a, metrics_b, *, method="ward", clusters=None, distance=None):
    """Clusters the 2n curves of n pairs together.

    Returns (labels_a (n,), labels_b (n,), linkage (2n − 1, 4)); rows 0..n−1 of the
    linkage's observations are the r_i, rows n..2n−1 the r_i*.
    """
    f = np.vstack([features(metrics_a), features(metrics_b)])
    link = linkage(standardize(f), method)
    labels = cut(link, clusters, distance)
    n = len(f) // 2
    return labels[:n], labels[n:], link
