"""Scenario-file entries (``Obstacle.from_dict``) and their dicts: the bad entry named word
for word, a file's errors quoted under the entry's key ("file"), a mesh or cloud read from a
file written back as that file, the ``solid`` flag passed to the reader."""

from __future__ import annotations

import numpy as np
import pytest

from opah.errors import OpahError
from opah.scene.kinds import Mesh, Obstacle, PointCloud

trimesh = pytest.importorskip("trimesh")

TYPES = "['box', 'capsule', 'cloud', 'hull', 'mesh', 'point', 'sphere']"


@pytest.fixture
def cube_stl(tmp_path):
    path = tmp_path / "cube.stl"
    trimesh.creation.box(extents=(1.0, 1.0, 1.0)).export(path)
    return path


@pytest.mark.parametrize(
    ("entry", "message"),
    [
        ([1, 2], "obstacle: expected a mapping with a 'type' key, got list"),
        ({"type": ["point"]}, f"type: unknown obstacle type ['point']; expected one of {TYPES}"),
        (
            {"type": "sphere", "center": [0, 0, 0]},
            "radius: missing for an obstacle of type 'sphere'",
        ),
        (
            {"type": "mesh", "vertices": np.eye(3).tolist()},
            "faces: missing for an obstacle of type 'mesh'",
        ),
    ],
)
def test_a_bad_entry_is_named(entry, message):
    with pytest.raises(OpahError) as e:
        Obstacle.from_dict(entry)
    assert str(e.value) == message


def test_a_file_and_inline_arrays_are_refused_together(cube_stl):
    entry = {"type": "mesh", "file": str(cube_stl), "vertices": np.eye(3).tolist()}
    with pytest.raises(OpahError) as e:
        Obstacle.from_dict(entry)
    assert str(e.value) == "vertices: give either 'file' or 'vertices' and 'faces', not both"


def test_a_files_error_is_quoted_under_the_entrys_key(tmp_path):
    bad = tmp_path / "bad.stl"
    bad.write_bytes(b"0123456789")
    with pytest.raises(OpahError) as e:
        Obstacle.from_dict({"type": "mesh", "file": str(bad)})
    assert str(e.value) == f"file: {bad}: not an STL file (10 bytes; a binary STL has at least 84)"


def test_a_mesh_read_from_a_file_keeps_its_solid_flag_and_is_written_as_the_file(cube_stl):
    closed = Obstacle.from_dict({"type": "mesh", "file": str(cube_stl)})
    assert closed.solid  # a closed, outward cube
    surface = Obstacle.from_dict({"type": "mesh", "file": str(cube_stl), "solid": False})
    assert isinstance(surface, Mesh) and not surface.solid
    assert surface.to_dict() == {"type": "mesh", "file": str(cube_stl), "solid": False}


def test_a_cloud_keeps_the_file_it_came_from(tmp_path):
    pts = np.array([[0.0, 0.0, 0.0], [1.0, 2.0, 3.0]])
    path = tmp_path / "pts.npy"
    np.save(path, pts)
    cloud = PointCloud.from_file(path)
    assert cloud.file == str(path)
    assert cloud.to_dict() == {"type": "cloud", "file": str(path)}
    assert PointCloud(pts).to_dict() == {"type": "cloud", "points": pts.tolist()}
    for bad, message in (
        (np.empty((0, 3)), "points: the point cloud is empty"),
        (
            [["x", 0, 0]],
            "points: cannot be read as an array of numbers (could not convert string to float: np.str_('x'))",
        ),
        (np.zeros((2, 2)), "points: expected an array of shape (n, 3), got (2, 2)"),
    ):
        with pytest.raises(OpahError) as e:
            PointCloud(bad)
        assert str(e.value) == message


def test_an_stl_file_is_told_from_its_size_and_header(tmp_path, cube_stl):
    ascii_stl = tmp_path / "cube_ascii.stl"
    ascii_stl.write_text(trimesh.exchange.stl.export_stl_ascii(trimesh.load(cube_stl)))
    assert Mesh.from_file(ascii_stl).solid  # "solid" and text: ASCII, parsed
    # A binary STL of 1 triangle has 80 + 4 + 50 bytes; this one (text, not "solid") 94.
    short = tmp_path / "short.stl"
    short.write_bytes(b"x" * 80 + (1).to_bytes(4, "little") + b"y" * 10)
    with pytest.raises(OpahError) as e:
        Mesh.from_file(short)
    assert str(e.value) == (
        f"path: {short}: not an STL file (a binary STL of 1 triangles has 134 bytes, this file "
        "94; an ASCII STL starts with 'solid')"
    )
    empty = tmp_path / "empty.stl"  # 84 bytes, 0 triangles: an STL, but no mesh
    empty.write_bytes(b"x" * 80 + (0).to_bytes(4, "little"))
    with pytest.raises(OpahError) as e:
        Mesh.from_file(empty)
    assert str(e.value) == f"path: {empty}: the file holds no triangles"


def test_an_ascii_stl_is_told_by_its_first_84_bytes_and_a_byte_of_128_is_not_text(tmp_path):
    # An ASCII STL whose solid name has a UTF-8 "é" starting at byte 84, just past the head
    # the test reads (80 header bytes + the 4 a binary STL's count takes): still ASCII, and
    # parsed (trimesh's cube, 12 faces). Reading more of the file would call it binary.
    text = trimesh.exchange.stl.export_stl_ascii(trimesh.creation.box(extents=(1.0, 1.0, 1.0)))
    body = text.split("\n", 1)[1].encode()
    named = tmp_path / "named.stl"
    head = b"solid " + b"a" * 78
    assert len(head) == 84
    named.write_bytes(head + "é".encode() + b"\n" + body)
    m = Mesh.from_file(named)
    assert m.solid and m.faces.shape == (12, 3)
    # "solid" then a byte of exactly 128 in the head: not text, so binary, and this one's
    # size (94 bytes) is not 84 + 50 × its count (1).
    binary = tmp_path / "binary.stl"
    binary.write_bytes(b"solid " + b"\x80" + b"x" * 73 + (1).to_bytes(4, "little") + b"y" * 10)
    with pytest.raises(OpahError) as e:
        Mesh.from_file(binary)
    assert str(e.value) == (
        f"path: {binary}: not an STL file (a binary STL of 1 triangles has 134 bytes, this file "
        "94; an ASCII STL starts with 'solid')"
    )
