"""Plan a scenario file whose obstacles include a triangle mesh (an STL part).

Makes a 4 × 4 × 4 box mesh with trimesh, writes a TOML scenario next to it (two rows of via
points, as in the paper's examples, plus the mesh), plans it and writes the result.

    python examples/plan_mesh_obstacle.py        # files go to the current directory
"""

from pathlib import Path

import trimesh

import opah
from opah.cli.plan import format_plan

# A box-shaped part centred between start and goal (scenario units).
part = trimesh.creation.box(extents=(4.0, 4.0, 4.0))
part.apply_translation((10.0, 10.0, 0.0))
part.export("part.stl")

Path("scenario.toml").write_text(
    """\
name = "mesh example"
start = [0, 0, 0]
goal = [20, 20, 0]
candidates = "pairs"   # every pair of the point obstacles gives a control polygon
margin = 0.5
samples = 2000
seed = 1

# Via points: the inner control points of the candidate polygons (and obstacles themselves).
[[obstacles]]
type = "point"
at = [4, 12, 3]
[[obstacles]]
type = "point"
at = [12, 4, -3]
[[obstacles]]
type = "point"
at = [16, 14, 4]

# The part, read from the STL file (a path relative to this file).
[[obstacles]]
type = "mesh"
file = "part.stl"
""",
    encoding="utf-8",
)

scenario = opah.Scenario.from_file("scenario.toml")
result = opah.plan(scenario)
print(format_plan(result, top=5))
if result.ok:
    best = result.best
    print(f"optimal λ = {best.shape}, length {best.length():.4f}")
    # The mesh is among the obstacles the certified clearance checked.
    print(f"clearance of the optimal curve: {result.pair.clearance:.4f} (margin 0.5)")
result.to_json("result.json")
print("wrote result.json")
