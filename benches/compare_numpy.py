"""opah's batch metrics against a vectorised numpy implementation, on the same samples.

Runs both on shape samples of the paper's Example 1 polygon r_4 (λ uniform in the paper's box,
seed 0) in one process: opah on S of them, numpy on the first S_np (numpy is about 30× slower,
and opah's calls must be long enough to time on a noisy machine). Prints samples/s of each,
their ratio, and the worst relative disagreement of the length (numpy's fixed rule has no
error control, so it is only the yardstick for speed). Both accuracy tiers of opah are timed
(``accuracy="default"`` and ``"fast"``, docs/accuracy.md), and the work per sample of each.
Usage: ``python benches/compare_numpy.py [--samples 1000000] [--numpy-samples 100000]``.

Medians of ``--repeat`` runs are quoted: the machines are shared and noisy.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np

import opah
from opah import _core
from opah.curve.reference import vectorized_metrics

P = np.array([[27.25, 9, 14], [22, 15, 12], [22, 14, 22], [37.25, 29, 29]], dtype=float)


def median_rate(fn, n, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return n / statistics.median(times), statistics.median(times)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=1_000_000, help="samples for opah")
    ap.add_argument("--numpy-samples", type=int, default=100_000, help="samples for numpy")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--nodes", type=int, default=32, help="Gauss–Legendre nodes for numpy")
    args = ap.parse_args()
    s = opah.sample_shapes(args.samples, seed=0)
    opah.batch_metrics(P, s[:1000])  # warm up the thread pool
    rust_rate, rust_t = median_rate(lambda: opah.batch_metrics(P, s), len(s), args.repeat)
    fast_rate, fast_t = median_rate(
        lambda: opah.batch_metrics(P, s, accuracy="fast"), len(s), args.repeat
    )

    # numpy in chunks so its (S, nodes, 3) temporaries stay in memory bounds.
    ns = s[: min(args.numpy_samples, len(s))]

    def numpy_all():
        for i in range(0, len(ns), 20_000):
            vectorized_metrics(P, ns[i : i + 20_000], nodes=args.nodes)

    np_rate, np_t = median_rate(numpy_all, len(ns), max(1, args.repeat // 2))
    m = opah.batch_metrics(P, s[:20_000])
    v = vectorized_metrics(P, s[:20_000], nodes=args.nodes)
    err = np.abs(v["length"] - m["length"]) / m["length"]
    print(
        f"batch_metrics, Example 1 r_4, {len(s)} samples (numpy: {len(ns)}), {os.cpu_count()} CPUs"
    )
    print(f"  opah (Rust, adaptive G15/K31): {rust_rate:12,.0f} samples/s  ({rust_t:.3f} s)")
    print(f"  opah, accuracy='fast':         {fast_rate:12,.0f} samples/s  ({fast_t:.3f} s)")
    print(f"  numpy (fixed {args.nodes}-node G–L): {np_rate:12,.0f} samples/s  ({np_t:.3f} s)")
    print(f"  ratio opah / numpy: {rust_rate / np_rate:.1f}x (fast: {fast_rate / np_rate:.1f}x)")
    print(f"  numpy length error vs opah: median {np.median(err):.1e}, max {err.max():.1e}")
    for acc in ("default", "fast"):
        w = _core.batch_metrics_work(P, s[:20_000], "nonnegative", accuracy=acc)
        print(
            f"  opah {acc} work per sample: {w['sqrt_per_sample']:.0f} sqrt + {w['div_per_sample']:.0f}"
            f" div ({w['bending_rules'] / w['samples']:.2f} + {w['distance_rules'] / w['samples']:.2f}"
            " rules of 32 lanes; numpy's fixed rule: 32 nodes)"
        )


if __name__ == "__main__":
    main()
