"""Ward linkage: scipy against fastcluster, n = 500 … 20000 clustered curves.

The planner clusters the 2K curves of its best K pairs (K = ``keep``, 1000 by default, so
2000 curves). This times the three ways to build that dendrogram:

* ``scipy``: ``scipy.cluster.hierarchy.linkage`` (condensed distance matrix, n²/2 floats);
* ``fc.vector``: ``fastcluster.linkage_vector`` (no distance matrix, O(n) memory);
* ``fc.matrix``: ``fastcluster.linkage`` (the distance matrix, like scipy);

and checks that each gives scipy's merge tree (the same pairs merged in the same order,
heights equal to rounding) and the same flat cut at the planner's default number of
clusters. The features are the planner's (z-scores of ∫κ, ∫|τ|, L) of the lowest-OP curves
of the paper's Example 1 among 4n uniform draws over its ten polygons, so they crowd
together as the kept pairs do.

Run: python benches/cluster_bench.py [--sizes 500 1000 2000 5000 10000 20000] [--repeat 3]
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np
from scipy.cluster import hierarchy

from opah import batch_metrics, sample_shapes
from opah.objectives import op_value
from opah.paper import examples
from opah.planning.clustering import cut, default_clusters, features, standardize


def planner_like_features(n: int, seed: int = 0) -> np.ndarray:
    """(n, 3) standardised features of the n lowest-OP of 4n draws of Example 1."""
    sc = examples.paper(1)
    polys = sc.polygons()
    per = -(-4 * n // len(polys))
    feats, ops = [], []
    for k, p in enumerate(polys):
        lam = sample_shapes(per, sc.shape_box, seed=seed + k)
        met = batch_metrics(p, lam, domain="any")
        feats.append(features(met))
        ops.append(op_value(met, sc.weights, sc.chord, sc.normalize))
    f, op = np.vstack(feats), np.concatenate(ops)
    return standardize(f[np.argsort(op, kind="stable")[:n]])


def same_tree(a: np.ndarray, b: np.ndarray) -> bool:
    """Same merges in the same order (either child order), heights equal to rounding."""
    return bool(
        np.array_equal(np.sort(a[:, :2], axis=1), np.sort(b[:, :2], axis=1))
        and np.array_equal(a[:, 3], b[:, 3])
        and np.allclose(a[:, 2], b[:, 2], rtol=1e-9, atol=1e-12)
    )


def same_cut(a: np.ndarray, b: np.ndarray, k: int) -> bool:
    """The same partition at ``k`` clusters (labels may be numbered differently)."""
    la, lb = cut(a, clusters=k), cut(b, clusters=k)
    pairs = set(zip(la.tolist(), lb.tolist(), strict=True))
    return len(pairs) == len(set(la.tolist())) == len(set(lb.tolist()))


def median_time(fn, z: np.ndarray, repeat: int) -> tuple[float, np.ndarray]:
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn(z)
        times.append(time.perf_counter() - t0)
    assert out is not None
    return float(np.median(times)), out


def main() -> None:
    import fastcluster

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[500, 1000, 2000, 5000, 10000, 20000])
    ap.add_argument("--repeat", type=int, default=3, help="runs per size below 10000 (1 above)")
    args = ap.parse_args()
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(
        f"fastcluster {fastcluster.__version__}; load average {load:.1f} on {os.cpu_count()} cores"
    )
    print(
        f"{'n':>6s} {'scipy s':>9s} {'fc.vector s':>11s} {'fc.matrix s':>11s} "
        f"{'scipy/vec':>9s} {'scipy/mat':>9s} {'dist MB':>8s}  same tree/cut (vec, mat)"
    )
    for n in args.sizes:
        z = planner_like_features(n)
        rep = args.repeat if n < 10000 else 1
        ts, ls = median_time(lambda x: hierarchy.linkage(x, method="ward"), z, rep)
        tv, lv = median_time(lambda x: fastcluster.linkage_vector(x, method="ward"), z, rep)
        tm, lm = median_time(lambda x: fastcluster.linkage(x, method="ward"), z, rep)
        k = default_clusters(n)
        print(
            f"{n:6d} {ts:9.3f} {tv:11.3f} {tm:11.3f} {ts / tv:9.2f} {ts / tm:9.2f} "
            f"{n * (n - 1) / 2 * 8 / 1e6:8.0f}  "
            f"{same_tree(ls, lv)}/{same_cut(ls, lv, k)}, {same_tree(ls, lm)}/{same_cut(ls, lm, k)}"
        )


if __name__ == "__main__":
    main()
