"""IK of a 500-point path on the Kinova Gen3 (target ≤ 20 ms), from Python.

The paths are the paper's three optimal curves, sampled at 500 points of constant arc-length
spacing and mapped by the shipped placements. Run: python benches/ik_bench.py [--points 500]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from opah import Curve
from opah.paper import datafiles as paper_data
from opah.paper import paper_placement
from opah.robot import arc_length_points, gen3

OPTIMAL = {
    1: (4, (-1.2134, 0.8085, 0.8449)),
    2: (5, (-0.3504, -0.5651, 1.4121)),
    3: (5, (-1.7566, 1.7882, 1.1029)),
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--points", type=int, default=500)
    ap.add_argument("--repeat", type=int, default=20)
    args = ap.parse_args()
    ex = paper_data.examples()["examples"]
    robot = gen3()
    for k, (row, lam) in OPTIMAL.items():
        e = ex[str(k)]
        c = Curve(np.array([e["start"], *e["rows"][row - 1], e["goal"]], float), lam, domain="any")
        pts = paper_placement(k).apply(c.evaluate(arc_length_points(c, args.points)[0]))
        robot.ik(pts)  # warm-up
        times = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            sol = robot.ik(pts)
            times.append(time.perf_counter() - t0)
        ms = 1e3 * np.array(times)
        print(
            f"example {k}: {args.points} points, median {np.median(ms):.2f} ms, "
            f"min {ms.min():.2f} ms "
            f"(target ≤ 20 ms); mean iterations/point {sol.iterations.mean():.2f}, "
            f"max error {sol.error.max():.1e} m, max joint step {sol.max_jump:.4f} rad"
        )


if __name__ == "__main__":
    main()
