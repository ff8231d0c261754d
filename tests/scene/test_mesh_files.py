"""Meshes as users export them: degenerate faces, NaN in a file, two sources, a corrupt STL, a
missing file. A mesh closed once its zero-area faces are dropped is solid (no false "clear"
inside it); a file is checked like inline arrays; every error names the file and the field."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest
import trimesh

import opah
from opah.cli import main
from opah.errors import OpahWarning
from opah.scene import Mesh, Scene

RADIUS = 10.0


def _sphere_with_degenerate_faces():
    s = trimesh.creation.icosphere(subdivisions=2, radius=RADIUS)
    v = np.asarray(s.vertices, dtype=np.float64)
    f = np.asarray(s.faces, dtype=np.int64)
    assert len(f) == 320 and s.is_watertight
    return v, np.vstack([f, [[0, 0, 1], [2, 2, 2]]])


def _scenario_with_mesh(folder, mesh_file):
    """A scenario file in ``folder`` whose obstacles[2] is the mesh ``mesh_file``."""
    scen = folder / "s.json"
    obstacles = [
        {"type": "point", "at": [6, 7, 6]},
        {"type": "point", "at": [8, 7, 8]},
        {"type": "mesh", "file": mesh_file},
    ]
    scen.write_text(json.dumps({"start": [5, 5, 5], "goal": [9, 9, 9], "obstacles": obstacles}))
    return scen


def cli(capsys, *argv):
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err.strip().splitlines()


def test_a_closed_mesh_with_zero_area_faces_is_solid_with_a_note():
    v, f = _sphere_with_degenerate_faces()
    with pytest.warns(OpahWarning, match="dropped 2 faces of zero area"):
        m = Mesh(v, f)
    assert m.solid
    assert len(m.faces) == 320  # the degenerate faces are not part of the solid's surface


@pytest.mark.parametrize("unused", [[0.0, 0.0, 0.0], [0.0, 0.0, 25.0]])
def test_vertices_no_face_uses_do_not_make_the_mesh_a_surface(unused):
    # OBJ files often list vertices no face uses; trimesh calls such a mesh not convex, which
    # once turned the sphere with zero-area faces into a surface (a curve inside it "clear").
    v, f = _sphere_with_degenerate_faces()
    with pytest.warns(OpahWarning, match="dropped 2 faces of zero area"):
        m = Mesh(np.vstack([v, [unused]]), f)
    assert m.solid and len(m.faces) == 320
    cp = np.array([[-3.0, 0, 0], [-1, 2, 0], [1, 2, 0], [3.0, 0, 0]])
    assert opah.clearance(opah.Curve(cp, (0.0, 0.0, 0.0)), [m]).distance <= 0.0


def test_a_curve_inside_the_repaired_solid_has_clearance_zero():
    v, f = _sphere_with_degenerate_faces()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", OpahWarning)
        scene = Scene([Mesh(v, f)])
    # A curve well inside the ball: 5 from the centre at most, 5 from the surface at least.
    cp = np.array([[-3.0, 0, 0], [-1, 2, 0], [1, 2, 0], [3.0, 0, 0]])
    c = opah.clearance(opah.Curve(cp, (0.0, 0.0, 0.0)), scene)
    assert c.distance <= 0.0 and c.lower_bound <= 0.0
    assert not opah.check_obstacles(cp, np.zeros((1, 3)), scene, margin=0.1)[0]


def test_a_plan_inside_the_mesh_is_infeasible(tmp_path):
    v, f = _sphere_with_degenerate_faces()
    mesh_file = tmp_path / "ball.obj"
    opah.mesh_io.write_mesh(mesh_file, v, f)
    sc = {
        "start": [-4.0, 0.0, 0.0],
        "goal": [4.0, 0.0, 0.0],
        "samples": 200,
        "obstacles": [
            {"type": "point", "at": [-1.0, 2.0, 0.0]},
            {"type": "point", "at": [1.0, 2.0, 0.0]},
            {"type": "mesh", "file": "ball.obj"},
        ],
    }
    path = tmp_path / "s.json"
    path.write_text(json.dumps(sc))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", OpahWarning)
        r = opah.plan(opah.Scenario.from_file(path))
    assert r.status == "infeasible"


def test_a_nan_vertex_in_an_obj_file_is_refused_naming_the_file(tmp_path, capsys):
    obj = tmp_path / "bad.obj"
    obj.write_text("v 0 0 0\nv 1 0 0\nv nan 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n")
    with pytest.raises(opah.OpahError, match=r"bad\.obj.*vertices\[2, 0\].*not finite"):
        Mesh.from_file(obj)
    scen = _scenario_with_mesh(tmp_path, "bad.obj")
    code, _, err = cli(capsys, "check", scen)
    assert code == 1 and len(err) == 1, err
    assert str(scen) in err[0] and "obstacles[2]" in err[0] and "not finite" in err[0], err


def test_file_and_inline_arrays_together_are_refused(tmp_path):
    v, f = _sphere_with_degenerate_faces()
    opah.mesh_io.write_mesh(tmp_path / "ball.obj", v, f[:320])
    d = {"type": "mesh", "file": "ball.obj", "vertices": v.tolist(), "faces": f[:320].tolist()}
    with pytest.raises(opah.OpahError, match="either 'file' or 'vertices' and 'faces'"):
        opah.scene.Obstacle.from_dict(d, tmp_path)


@pytest.mark.parametrize(
    "content",
    [b"garbage " * 40, b"\x00" * 80 + b"\xff\xff\xff\x7f" + b"\x00" * 10, b"solid x\nfacet oops\n"],
)
def test_a_corrupt_stl_is_a_proper_message(tmp_path, capsys, content):
    stl = tmp_path / "part.stl"
    stl.write_bytes(content)
    with pytest.raises(opah.OpahError) as err:
        Mesh.from_file(stl)
    msg = str(err.value)
    assert str(stl) in msg and "ModuleNotFoundError" not in msg and "charset" not in msg, msg


def test_a_missing_mesh_names_the_scenario_and_the_obstacle(tmp_path, capsys):
    scen = _scenario_with_mesh(tmp_path, "gone.stl")
    with pytest.raises(opah.MissingFileError) as err:  # exported at the top level
        opah.Scenario.from_file(scen)
    assert isinstance(err.value, opah.OpahError) and isinstance(err.value, FileNotFoundError)
    assert opah.MissingFileError is opah.errors.MissingFileError
    msg = str(err.value)
    assert str(scen) in msg and "obstacles[2]" in msg and "gone.stl" in msg, msg
    code, _, lines = cli(capsys, "check", scen)
    assert code == 1 and len(lines) == 1 and str(scen) in lines[0] and "obstacles[2]" in lines[0]


def test_on_a_concave_mesh_only_faces_on_its_edges_are_dropped():
    # A torus is not convex: a segment joining two far vertices may pass outside it, so a
    # zero-area face along one is kept (the mesh stays a surface); one along an existing
    # edge loses nothing and is dropped.
    t = trimesh.creation.torus(major_radius=5, minor_radius=1.5)
    v = np.asarray(t.vertices, dtype=np.float64)
    f = np.asarray(t.faces, dtype=np.int64)
    a, b = int(f[0, 0]), int(f[0, 1])  # an edge of the torus
    far = int(np.argmax(np.linalg.norm(v - v[a], axis=1)))
    with pytest.warns(OpahWarning, match="dropped 1 faces of zero area"):
        assert Mesh(v, np.vstack([f, [[a, a, b]]])).solid
    with pytest.warns(OpahWarning, match="not closed"):
        assert not Mesh(v, np.vstack([f, [[a, a, far]]])).solid
