"""The chord on the paper's three scenes: ``plan(..., candidates="auto")`` against its target.

Target (docs/planning.md): the chord is returned, length ≤ 1.0001 × ‖goal − start‖, in ≤ 10 ms
of planning (``timings["total"]``, the plan call itself). Prints per example the family that
won, the length ratio, the certified clearance and the median and worst of ``--repeat`` plans
after one warm-up plan. Beside it, the paper's ``rows`` plan at the scenario's 10⁴ samples.

Run (on a shared machine, under the lock):
    python benches/chord_bench.py [--repeat 50]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import opah
from opah.paper.examples import paper


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=50)
    args = ap.parse_args()
    for n in (1, 2, 3):
        sc = paper(n, candidates="auto")
        chord = float(np.linalg.norm(sc.goal - sc.start))
        opah.plan(sc)  # warm-up
        wall, total = [], []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            r = opah.plan(sc)
            wall.append(time.perf_counter() - t0)
            total.append(r.timings["total"])
        ratio = r.best.length() / chord
        t0 = time.perf_counter()
        rows = opah.plan(paper(n))
        rows_s = time.perf_counter() - t0
        ok = r.settings["family"] == "chord" and ratio <= 1.0001 and max(total) <= 0.010
        print(
            f"example {n}: family {r.settings['family']}, length/chord {ratio:.12f}, "
            f"clearance {r.pair.clearance:.4f}; plan median {1e3 * statistics.median(total):.3f} ms, "
            f"worst {1e3 * max(total):.3f} ms (wall median {1e3 * statistics.median(wall):.3f} ms) "
            f"[{'meets' if ok else 'MISSES'} the target]; paper rows at {sc.samples} samples: "
            f"{rows_s:.3f} s, length {rows.best.length():.4f}, clearance "
            f"{rows.pair.best_clearance:.4f}"
        )


if __name__ == "__main__":
    main()
