"""Wall time and peak memory of ``opah.plan`` on the paper's Example 1.

Target (issue 4): 100,000 (λ, λ*) pairs per polygon — 10 polygons, 2,000,000 curves — in
≤ 5 s wall on a 2-core machine, clustering included, peak memory ≤ 1 GiB.
Usage: ``python benches/plan_bench.py [--samples 100000] [--repeat 3]``.
"""

from __future__ import annotations

import argparse
import resource
import statistics
import time

import opah


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=100_000)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    sc = opah.examples.paper(1)
    walls, stages = [], []
    for i in range(args.repeat):
        t0 = time.perf_counter()
        r = opah.plan(sc, samples=args.samples, seed=i)
        walls.append(time.perf_counter() - t0)
        stages.append(r.timings)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # KiB -> MiB on Linux
    med = statistics.median(walls)
    print(f"opah.plan, Example 1, {args.samples} pairs/polygon, {r.settings['curves']:,} curves")
    print(
        f"  wall: median {med:.2f} s of {args.repeat} (runs: {', '.join(f'{w:.2f}' for w in walls)})"
    )
    keys = [k for k in stages[0] if k != "total"]
    print(
        "  stages (median s): "
        + ", ".join(f"{k} {statistics.median(s[k] for s in stages):.2f}" for k in keys)
    )
    print(
        f"  peak RSS: {peak:.0f} MiB; status {r.status}; {int(r.counts['valid_pairs'].sum()):,} valid pairs"
    )


if __name__ == "__main__":
    main()
