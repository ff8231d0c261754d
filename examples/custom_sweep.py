"""A custom sweep: the metrics of many λ on one polygon, the best ones plotted.

Draws 50,000 shape vectors λ in the paper's box, computes every curve's metrics in the Rust
core in one call, keeps the curves that clear an obstacle, ranks them by length and draws
the five shortest against the classical Bézier curve (λ = 0).

    python examples/custom_sweep.py             # writes sweep.png to the current directory
"""

import numpy as np

import opah
from opah.obstacles import Scene, Sphere
from opah.plot import plot_lengths, plot_paths

polygon = np.array([[0.0, 0.0, 0.0], [2.0, 6.0, 1.0], [8.0, 6.0, -1.0], [10.0, 0.0, 0.0]])
shapes = opah.sample_shapes(50_000, box=opah.PAPER_BOX, seed=7)  # (n, 3)

metrics = opah.batch_metrics(polygon, shapes)  # dict of (n,) arrays, one entry per metric
scene = Scene([Sphere((5.0, 4.0, 0.0), 1.0)])
# Certified: value ≥ margin exactly when the curve keeps the margin from every obstacle.
clear = opah.batch_clearance(polygon, shapes, scene, margin=0.25)  # (n,)
valid = clear >= 0.25

order = np.flatnonzero(valid)[np.argsort(metrics["length"][valid], kind="stable")]
best = shapes[order[:5]]
print(f"{valid.sum()} of {len(shapes)} curves keep 0.25 from the sphere")
for lam, length in zip(best, metrics["length"][order[:5]], strict=True):
    print(f"  λ = ({lam[0]:+.4f}, {lam[1]:+.4f}, {lam[2]:+.4f})  length {length:.4f}")

rows = np.vstack([best, np.zeros(3)])  # the last row λ = 0 is the CBC, drawn black
fig = plot_paths(
    polygon,
    rows,
    obstacles=scene,
    title="The five shortest curves clear of the sphere, and the CBC",
)
fig.savefig("sweep.png", dpi=80)
plot_lengths(polygon, rows).savefig("sweep_lengths.png", dpi=80)
print("wrote sweep.png and sweep_lengths.png")
