"""Fuzz target: mesh files (hypothesis). A closed icosphere written as OBJ, STL or PLY, then
edited — zero-area faces added, faces removed (open), flipped, a vertex set to NaN or moved
to a huge coordinate, bytes cut off — reads back as a Mesh or fails with an OpahError that
names the file; an accepted mesh that is still closed is solid, and a curve at its centre
then has clearance 0 (never a false "clear" inside it)."""

from __future__ import annotations

import warnings

import numpy as np
import trimesh
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import opah
from opah.errors import OpahWarning
from opah.mesh_io import write_mesh
from opah.scene import Mesh, Scene

FAST = settings(deadline=20_000, suppress_health_check=[HealthCheck.too_slow], max_examples=80)

BALL = trimesh.creation.icosphere(subdivisions=1, radius=5.0)
V0 = np.asarray(BALL.vertices, dtype=np.float64)
F0 = np.asarray(BALL.faces, dtype=np.int64)

edits = st.lists(
    st.one_of(
        st.tuples(st.just("degenerate"), st.integers(0, len(V0) - 1), st.integers(0, len(V0) - 1)),
        st.tuples(st.just("drop"), st.integers(0, len(F0) - 1), st.just(0)),
        st.tuples(st.just("flip"), st.integers(0, len(F0) - 1), st.just(0)),
        st.tuples(st.just("nan"), st.integers(0, len(V0) - 1), st.integers(0, 2)),
        st.tuples(st.just("huge"), st.integers(0, len(V0) - 1), st.sampled_from([1e49, 1e60])),
        st.tuples(st.just("truncate"), st.integers(1, 200), st.just(0)),
    ),
    max_size=4,
)


def _write(tmp, fmt, v, f, truncate):
    path = tmp / f"m{fmt}"
    if fmt == ".obj":  # written by hand: the writer refuses NaN, a user's exporter may not
        lines = [f"v {x!r} {y!r} {z!r}" for x, y, z in v.tolist()]
        lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in f.tolist()]
        path.write_text("\n".join(lines) + "\n")
    elif np.isfinite(v).all() and np.abs(v).max() < 3e38:  # STL stores float32
        write_mesh(path, v, f)
    else:
        with warnings.catch_warnings():  # float32 overflow: inf in the file, as intended
            warnings.simplefilter("ignore", RuntimeWarning)
            trimesh.Trimesh(vertices=v, faces=f, process=False).export(path)
    if truncate:
        data = path.read_bytes()
        path.write_bytes(data[: max(0, len(data) - truncate)])
    return path


@FAST
@given(fmt=st.sampled_from([".obj", ".stl", ".ply"]), plan=edits)
def test_edited_mesh_files_read_or_fail_naming_the_file(tmp_path_factory, fmt, plan):
    v, f = V0.copy(), F0.copy()
    truncate = 0
    for kind, a, b in plan:
        if kind == "degenerate":
            f = np.vstack([f, [[a, a, b]]])
        elif kind == "drop" and a < len(f):
            f = np.delete(f, a, axis=0)
        elif kind == "flip" and a < len(f):
            f[a] = f[a, ::-1]
        elif kind == "nan":
            v[a, b] = np.nan
        elif kind == "huge":
            v[a, 0] = b
        elif kind == "truncate":
            truncate = a
    path = _write(tmp_path_factory.mktemp("mesh"), fmt, v, f, truncate)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", OpahWarning)
            mesh = Mesh.from_file(path)
            scene = Scene([mesh])
    except opah.OpahError as exc:
        assert str(path) in str(exc), exc
        return
    assert np.isfinite(mesh.vertices).all()
    # A moved vertex may make the surface cross itself; then "inside" is the core's parity
    # and the centre need not be in it. Without moves the solid is the ball.
    if mesh.solid and not any(kind == "huge" for kind, _, _ in plan):
        cp = np.array([[-0.3, 0, 0], [-0.1, 0.1, 0], [0.1, 0.1, 0], [0.3, 0, 0]])
        assert opah.clearance(opah.Curve(cp, (0.0, 0.0, 0.0)), scene).distance <= 0.0
