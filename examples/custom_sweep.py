"""A custom sweep with opah.sweep: a scenario of your own, its statistics, the best curves plotted.

Two via points give one control polygon (start, A, B, goal); a sphere sits in the way.
:func:`opah.sweep` draws 25,000 (λ, λ*) pairs in the paper's box (50,000 curves), checks
each curve's certified clearance in the Rust core, and reduces the sweep to the valid counts,
the five best pairs by OP_sum (here weighted towards short, smooth paths) and summary
statistics of every valid curve's metrics. The best member of each of the five pairs is then
drawn against the classical Bézier curve (λ = 0).

    python examples/custom_sweep.py     # writes sweep.png and sweep_lengths.png here
"""

import numpy as np

import opah
from opah.plot import plot_lengths, plot_paths
from opah.scene import Point, Sphere

scenario = opah.Scenario(
    name="custom sweep",
    start=(0.0, 0.0, 0.0),
    goal=(10.0, 0.0, 0.0),
    obstacles=[Point((2.0, 6.0, 1.0)), Point((8.0, 6.0, -1.0)), Sphere((5.0, 2.0, 0.0), 1.0)],
    margin=0.25,  # every curve must keep 0.25 from every obstacle, via points included
    weights=(0.1, 0.3, 0.1, 0.5),  # jerk, curvature, distance, length
    samples=25_000,
    seed=7,
)

result = opah.sweep(scenario, reducers=("counts", "best", "summary"), keep=5)
print(result.format())

counts = result.counts
length = result.summary["all"]["length"].as_dict()
print(
    f"{counts.valid_curves.sum():,} of {result.curves:,} curves keep 0.25 from the obstacles; "
    f"their median length is {length['median']:.4f} (CBC {opah.Curve(scenario.polygons()[0]).length():.4f})"
)

best = result.best  # sorted by OP_sum; shape (5, 2, 3): λ and λ* of each pair
side = np.argmin(best.op, axis=1)  # the pair's better member
shapes = best.shape[np.arange(len(best)), side]  # (5, 3)
for lam, op in zip(shapes, best.op.min(axis=1), strict=True):
    print(f"  λ = ({lam[0]:+.4f}, {lam[1]:+.4f}, {lam[2]:+.4f})  OP {op:.4f}")

polygon = scenario.polygons()[0]  # (4, 3) control points
rows = np.vstack([shapes, np.zeros(3)])  # the last row, λ = 0, is the CBC, drawn black
fig = plot_paths(
    polygon, rows, obstacles=scenario.obstacles, title="The five best pairs' curves, and the CBC"
)
fig.savefig("sweep.png", dpi=80)
plot_lengths(polygon, rows).savefig("sweep_lengths.png", dpi=80)
print("wrote sweep.png and sweep_lengths.png")
