"""Wall time and peak memory of ``opah.plan`` on the paper's Example 1.

Target: 100,000 (λ, λ*) pairs per polygon — 10 polygons, 2,000,000 curves — in
≤ 5 s wall on a 2-core machine, clustering included, peak memory ≤ 1 GiB; since tightened to ≤ 0.6 s wall.
The CPU seconds (user + system, all threads) are printed beside the wall time: on a shared
machine they say how much work a run did when the wall time says mostly how loaded it was.
Usage: ``python benches/plan_bench.py [--samples 100000] [--repeat 3]``.
"""

from __future__ import annotations

import argparse
import resource
import statistics
import time

import opah


def _cpu() -> float:
    ru = resource.getrusage(resource.RUSAGE_SELF)
    return ru.ru_utime + ru.ru_stime


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=100_000)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    sc = opah.examples.paper(1)
    walls, cpus, stages = [], [], []
    for i in range(args.repeat):
        c0 = _cpu()
        t0 = time.perf_counter()
        r = opah.plan(sc, samples=args.samples, seed=i)
        walls.append(time.perf_counter() - t0)
        cpus.append(_cpu() - c0)
        stages.append(r.timings)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # KiB -> MiB on Linux
    med = statistics.median(walls)
    print(f"opah.plan, Example 1, {args.samples} pairs/polygon, {r.settings['curves']:,} curves")
    print(
        f"  wall: median {med:.2f} s of {args.repeat} (runs: {', '.join(f'{w:.2f}' for w in walls)})"
    )
    print(f"  cpu (user + system, all threads): median {statistics.median(cpus):.2f} s")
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
