"""Joint motion of a Kinova Gen3 along a planned path, written to CSV.

Plans the paper's Example 2 (a few thousand samples), solves seeded IK along the optimal
curve under the placement shipped for that example, times it with trapezoidal velocity
profiles and writes t, q, q̇, q̈ of the 7 joints.

    python examples/joint_motion_csv.py         # writes motion.csv to the current directory
"""

import csv

import numpy as np

import opah

result = opah.plan(opah.examples.paper(2), samples=1000, seed=0)
best, partner = result.joint_trajectory(n_points=60)  # (optimal curve, its pair)
best.to_csv("motion.csv")

with open("motion.csv", newline="") as f:
    rows = list(csv.reader(f))
print(f"wrote motion.csv: {len(rows) - 1} rows, columns {rows[0][:4]} ...")
print(
    f"duration {best.duration:.3f} s, peak |q̇| {np.abs(best.qd).max():.3f} rad/s, "
    f"IK error ≤ {best.info['ik'].error.max():.1e} m"
)
