"""Points of constant arc-length spacing: the core's one-sweep table against the numpy table
opah.robot used before and against n calls of ``parameter_at_length``.

The curves are the paper's three optimal paths. Prints the median of ``--repeat`` runs per
method and the ratios. Run: python benches/arclength_bench.py [--points 200] [--repeat 30]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from opah import Curve
from opah.curve.reference import arc_length_table
from opah.paper import datafiles as paper_data

OPTIMAL = {
    1: (4, (-1.2134, 0.8085, 0.8449)),
    2: (5, (-0.3504, -0.5651, 1.4121)),
    3: (5, (-1.7566, 1.7882, 1.1029)),
}


def median_s(f, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--points", type=int, default=200)
    ap.add_argument("--repeat", type=int, default=30)
    args = ap.parse_args()
    ex = paper_data.examples()["examples"]
    n = args.points
    for k, (row, lam) in OPTIMAL.items():
        e = ex[str(k)]
        c = Curve(np.array([e["start"], *e["rows"][row - 1], e["goal"]], float), lam, domain="any")
        s = np.linspace(0.0, c.length(), n)
        core = median_s(lambda c=c: c.arc_length_points(n), args.repeat)
        table = median_s(lambda c=c: arc_length_table(c, n), args.repeat)
        exact = median_s(lambda c=c, s=s: c.parameter_at_length(s), max(3, args.repeat // 10))
        dt = np.abs(c.arc_length_points(n)[0] - arc_length_table(c, n)).max()
        print(
            f"example {k}: {n} points  core {core * 1e3:.3f} ms  numpy table {table * 1e3:.3f} ms "
            f"({table / core:.1f}x)  parameter_at_length {exact * 1e3:.2f} ms ({exact / core:.0f}x)"
            f"  max |Δt| core vs table {dt:.1e}"
        )


if __name__ == "__main__":
    main()
