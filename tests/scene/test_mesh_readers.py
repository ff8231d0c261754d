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
