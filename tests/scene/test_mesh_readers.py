"""Meshes and point clouds from arrays and files: each bad input refused with its own words
(the argument, and for a file the path and the entry by its row in the file), the error
classes kept, and what is read equal to what the file holds: trimesh's own triangles of the
file (unmerged) against the merged mesh's, the numbers written to a text file."""

from __future__ import annotations

import numpy as np
import pytest

from opah.errors import ArrayShapeError, DegenerateError, NonFiniteError, OpahError
from opah.scene.kinds import Mesh, PointCloud

trimesh = pytest.importorskip("trimesh")

TETRA = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
FACES = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
BIG = "exceeds 1e50 in magnitude: distances would overflow float64 (rescale the scene's units)"


@pytest.mark.parametrize(
    ("vertices", "faces", "solid", "cls", "message"),
    [
        (np.zeros((0, 3)), FACES, None, DegenerateError, "vertices: the mesh has no vertices"),
        (
            np.zeros((4, 2)),
            FACES,
            None,
            ArrayShapeError,
            "vertices: expected an array of shape (n, 3), got (4, 2)",
        ),
        (
            np.vstack([TETRA[:1], [[1e60, 0, 0]], TETRA[2:3], [[0, 0, 1e300]]]),
            FACES,
            None,
            OpahError,
            f"vertices[1, 0] = 1e60 {BIG}",
        ),
        (
            TETRA,
            [["a", 0, 0]],
            None,
            OpahError,
            "faces: cannot be read as integer indices (invalid literal for int() with base "
            "10: np.str_('a'))",
        ),
        (TETRA, np.zeros((0, 3), int), None, DegenerateError, "faces: the mesh has no faces"),
        (
            TETRA,
            [[0, 1], [1, 2]],
            None,
            ArrayShapeError,
            "faces: expected an array of shape (m, 3), got (2, 2)",
        ),
        (TETRA, [[0, 1, 2.5]], None, OpahError, "faces: expected integer vertex indices"),
        (
            TETRA,
            [[-1, 1, 2]],
            None,
            OpahError,
            "faces: vertex indices must lie in [0, 4), got -1..2",
        ),
        (TETRA, [[0, 1, 4]], None, OpahError, "faces: vertex indices must lie in [0, 4), got 0..4"),
        (
            TETRA,
            [[0, 0, 1], [1, 1, 2]],
            None,
            DegenerateError,
            "faces: every face of the mesh has zero area",
        ),
        (
            # Three points on a line away from the origin: zero area however it is measured.
            np.array([[1.0, 1.0, 0.0], [2.0, 1.0, 0.0], [3.0, 1.0, 0.0]]),
            [[0, 1, 2]],
            None,
            DegenerateError,
            "faces: every face of the mesh has zero area",
        ),
        (
            [["x", 0, 0], [1, 0, 0], [0, 1, 0]],
            [[0, 1, 2]],
            None,
            OpahError,
            "vertices: cannot be read as an array of numbers (could not convert string to "
            "float: np.str_('x'))",
        ),
        (TETRA, FACES, 1, OpahError, "solid: expected True, False or None, got 1"),
        (TETRA, FACES, "yes", OpahError, "solid: expected True, False or None, got 'yes'"),
    ],
)
def test_a_bad_mesh_argument_is_named(vertices, faces, solid, cls, message):
    with pytest.raises(OpahError) as e:
        Mesh(vertices, faces, solid=solid)
    assert type(e.value) is cls and str(e.value) == message


def test_a_mesh_keeps_its_arrays_read_only_and_its_solid_flag():
    m = Mesh(TETRA, FACES, solid=np.bool_(False), file=None)
    assert m.solid is False and m.file is None
    np.testing.assert_array_equal(m.vertices, TETRA)
    np.testing.assert_array_equal(m.faces, FACES)
    assert m.faces.dtype == np.int64
    assert not m.vertices.flags.writeable and not m.faces.flags.writeable
    assert Mesh(TETRA, FACES).solid is True  # closed and outward
    assert Mesh(TETRA, FACES, file=123).file == "123"


def _write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_a_mesh_file_is_read_merged_and_equal_to_its_triangles(tmp_path):
    cube = trimesh.creation.box(extents=(1.0, 2.0, 3.0))
    stl = tmp_path / "CUBE.STL"  # the suffix in capitals: still STL
    cube.export(stl, file_type="stl")
    raw = trimesh.load(str(stl), force="mesh", process=False)
    assert len(raw.vertices) == 36  # STL repeats each corner of each triangle
    m = Mesh.from_file(stl)
    assert m.vertices.shape == (8, 3) and m.faces.shape == (12, 3)
    np.testing.assert_array_equal(m.vertices[m.faces], raw.triangles)
    assert m.solid and m.file == str(stl)
    assert Mesh.from_file(stl, solid=False).solid is False


@pytest.mark.parametrize(
    ("name", "text", "cls", "message"),
    [
        ("m.xyzzy", "x", OpahError, "unknown mesh format '.xyzzy' (use STL, OBJ or PLY)"),
        (
            "bad.ply",
            "ply\nformat ascii 1.0\nelement vertex 3\nend_header\n1 2\n",
            OpahError,
            "cannot read the mesh (not a valid PLY file: KeyError: 'x')",
        ),
        (
            "bad.obj",
            "v 0 0 0\nv 1 0 0\nf 1 2 9\n",
            OpahError,
            "cannot read the mesh (not a valid OBJ file: IndexError: index 8 is out of bounds "
            "for axis 0 with size 2)",
        ),
        ("nof.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n", DegenerateError, "the file holds no triangles"),
        (
            "line.obj",
            "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n",
            DegenerateError,
            "faces: every face of the mesh has zero area",
        ),
        (
            "nan.obj",
            "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n",
            NonFiniteError,
            "vertices: vertices[2, 0] = nan is not finite",
        ),
        # Row 2 of the file (the merge would sort it to row 1).
        (
            "big.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1e60 0\nf 1 2 3\n",
            OpahError,
            f"vertices[2, 1] = 1e60 {BIG}",
        ),
    ],
)
def test_a_bad_mesh_file_is_named_with_its_path(tmp_path, name, text, cls, message):
    p = _write(tmp_path, name, text)
    with pytest.raises(OpahError) as e:
        Mesh.from_file(p)
    assert type(e.value) is cls and str(e.value) == f"path: {p}: {message}"


@pytest.mark.parametrize(
    ("name", "text"),
    [
        ("ok.CSV", "1,2,3\n4 5 6\n"),  # commas or whitespace, any case of suffix
        ("ok.xyz", "1 2 3\n4 5 6\n"),
        (
            "ok.ply",
            "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
            "property float z\nend_header\n1 2 3\n4 5 6\n",
        ),
    ],
)
def test_a_cloud_file_holds_the_points_written_to_it(tmp_path, name, text):
    p = _write(tmp_path, name, text)
    c = PointCloud.from_file(p)
    np.testing.assert_array_equal(c.points, [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
    assert c.points.dtype == np.float64 and c.file == str(p)


def test_a_npy_cloud_is_its_array(tmp_path):
    pts = np.random.default_rng(3).normal(size=(50, 3))
    p = tmp_path / "pts.npy"
    np.save(p, pts)
    c = PointCloud.from_file(p)
    np.testing.assert_array_equal(c.points, pts)
    assert c.file == str(p)


@pytest.mark.parametrize(
    ("name", "text", "cls", "message"),
    [
        ("c.foo", "1 2 3", OpahError, "unknown point-cloud format '.foo'"),
        ("e.txt", "", DegenerateError, "points: the point cloud is empty"),
        (
            "r.xyz",
            "1 2 3\n4 5\n",
            OpahError,
            "cannot read points (ValueError: the number of columns changed from 3 to 2 at row "
            "2; use `usecols` to select a subset and avoid this error)",
        ),
        ("n.csv", "1,2,3\nnan,1,1\n", NonFiniteError, "points: points[1, 0] = nan is not finite"),
        (
            "t.txt",
            "1 2\n3 4\n",
            ArrayShapeError,
            "points: expected an array of shape (n, 3), got (2, 2)",
        ),
        (
            "bad.ply",
            "ply\nformat ascii 1.0\nelement vertex 3\nend_header\n1 2\n",
            OpahError,
            "cannot read points (KeyError: 'x')",
        ),
    ],
)
def test_a_bad_cloud_file_is_named_with_its_path(tmp_path, name, text, cls, message):
    p = _write(tmp_path, name, text)
    with pytest.raises(OpahError) as e:
        PointCloud.from_file(p)
    assert type(e.value) is cls and str(e.value) == f"path: {p}: {message}"


def test_a_pickled_npy_cloud_is_refused(tmp_path):
    p = tmp_path / "o.npy"
    np.save(p, np.array([{"a": 1}], dtype=object), allow_pickle=True)
    with pytest.raises(OpahError) as e:
        PointCloud.from_file(p)
    assert str(e.value) == (
        f"path: {p}: cannot read points (ValueError: Object arrays cannot be loaded when "
        "allow_pickle=False)"
    )


def test_a_missing_file_is_named_under_path(tmp_path):
    for read, name in ((Mesh.from_file, "m.stl"), (PointCloud.from_file, "c.xyz")):
        with pytest.raises(FileNotFoundError) as e:
            read(tmp_path / name)
        assert str(e.value) == f"path: no such file: {tmp_path / name}"


def test_without_trimesh_a_mesh_file_says_what_to_install(tmp_path, monkeypatch):
    import sys

    p = _write(tmp_path, "m.obj", "v 0 0 0\n")
    monkeypatch.setitem(sys.modules, "trimesh", None)  # `import trimesh` raises ImportError
    with pytest.raises(OpahError) as e:
        Mesh.from_file(p)
    assert str(e.value) == "path: reading mesh files needs trimesh (pip install 'opah[mesh]')"


def test_trimesh_guessing_a_text_encoding_is_no_missing_extra(tmp_path, monkeypatch):
    # trimesh imports an encoding detector for text it cannot decode: an ImportError from
    # inside the reader means an unreadable file, said without the module's name.
    p = _write(tmp_path, "m.obj", "v 0 0 0\n")

    def load(*args, **kwargs):
        raise ModuleNotFoundError("No module named 'charset_normalizer'")

    monkeypatch.setattr(trimesh, "load", load)
    with pytest.raises(OpahError) as e:
        Mesh.from_file(p)
    assert str(e.value) == f"path: {p}: cannot read the mesh (not a valid OBJ file)"


def test_a_file_of_several_meshes_is_read_as_one(tmp_path):
    # A GLB of two unit cubes 3 apart: trimesh loads a scene, which the reader concatenates
    # (16 vertices, 24 faces, both closed: solid); its triangles are the two cubes'.
    a = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    b = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    b.apply_translation([3.0, 0.0, 0.0])
    p = tmp_path / "two.glb"
    trimesh.Scene([a, b]).export(p)
    m = Mesh.from_file(p)
    assert m.vertices.shape == (16, 3) and m.faces.shape == (24, 3) and m.solid
    got = {tuple(sorted(map(tuple, t))) for t in m.vertices[m.faces]}
    want = {tuple(sorted(map(tuple, t))) for t in np.vstack([a.triangles, b.triangles])}
    assert got == want


def test_a_mesh_file_of_vertices_alone_holds_no_triangles(tmp_path):
    p = _write(
        tmp_path,
        "v.ply",
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n",
    )
    with pytest.raises(DegenerateError) as e:
        Mesh.from_file(p)
    assert str(e.value) == f"path: {p}: the file holds no triangles"


def test_a_vertex_at_the_magnitude_limit_itself_is_accepted():
    from opah.scene import Scene

    v = TETRA.copy()
    v[3, 2] = 1e50  # the limit: |x| ≤ 1e50 (the core's own check), so a scene accepts it
    m = Mesh(v, FACES)
    assert len(Scene([m])) == 1
    v[3, 2] = np.nextafter(1e50, np.inf)
    with pytest.raises(OpahError, match=r"^vertices\[3, 2\] = "):
        Mesh(v, FACES)


def test_a_cloud_file_of_one_point_is_one_row(tmp_path):
    c = PointCloud.from_file(_write(tmp_path, "one.xyz", "1 2 3\n"))
    np.testing.assert_array_equal(c.points, [[1.0, 2.0, 3.0]])


def test_solid_asked_of_an_open_mesh_is_refused_naming_its_file():
    open_faces = FACES[:2]  # two faces of the tetrahedron: 4 edges bound only one face
    detail = "the mesh is not closed (4 edges bound only one face), so it has no inside"
    with pytest.raises(OpahError) as e:
        Mesh(TETRA, open_faces, solid=True)
    assert str(e.value) == f"solid: {detail}"
    with pytest.raises(OpahError) as e:
        Mesh(TETRA, open_faces, solid=True, file="part.obj")
    assert str(e.value) == f"solid: part.obj: {detail}"
    assert Mesh(TETRA, open_faces, solid=False).solid is False
