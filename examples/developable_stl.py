"""A developable robot-pose surface, exported as an STL mesh.

Takes the optimal curve of the paper's Example 1 and its best developable partner (the same
curve with one λ changed, so every ruling is parallel: Δ(t) ≡ 0), checks the developability
degree and writes the surface as an STL file.

    python examples/developable_stl.py          # writes developable.stl to the current directory
"""

import trimesh

import opah

result = opah.plan(opah.examples.paper(1), samples=1000, seed=0)
surface = result.developable_surface()  # None when no single-λ partner clears the obstacles
if surface is None:
    raise SystemExit("no developable partner of the optimal curve clears the obstacles")

summary = opah.surface_summary(surface)
print(f"λ_A = {summary['shape_a']}, λ_B = {summary['shape_b']}")
print(
    f"max |Δ| / H = {summary['relative_developability']:.1e}: developable = {summary['developable']}"
)

path = surface.export("developable.stl")
mesh = trimesh.load(path)  # read back with the library users use
print(f"wrote {path}: {len(mesh.faces)} triangles, area {mesh.area:.2f}")
