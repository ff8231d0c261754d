"""Meshes are checked for closedness and winding; a repairable one is repaired.

The case that asked for it: a closed STL with one flipped face was taken as a surface only, so a curve
inside it was certified clear (7.6 instead of 0) without a word.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import opah
from opah import OpahError
from opah.errors import OpahWarning
from opah.scene import Mesh

trimesh = pytest.importorskip("trimesh")

BOX = trimesh.creation.box(extents=[20.0, 20.0, 20.0])
# A curve wholly inside the box, ≥ 7.6 from its surface (x = ±10 walls): the number once reported.
INSIDE = opah.Curve([[-2.4, 0, 0], [-1, 1, 0], [1, 1, 0], [2.4, 0, 0]], shape=(0, 0, 0))


def _stl(tmp_path, faces, name="part.stl"):
    p = tmp_path / name
    trimesh.Trimesh(BOX.vertices, faces, process=False).export(p)
    return p


def test_closed_stl_with_one_flipped_face_is_repaired(tmp_path):
    f = BOX.faces.copy()
    f[5] = f[5][::-1]
    p = _stl(tmp_path, f)
    with pytest.warns(OpahWarning, match=r"part\.stl: 1 of the 12 faces .* repaired"):
        m = Mesh.from_file(p)
    assert m.solid
    # trimesh agrees that the repaired faces are consistent and enclose +volume.
    t = trimesh.Trimesh(m.vertices, m.faces, process=False)
    assert t.is_winding_consistent and t.is_watertight and t.volume > 0
    r = opah.clearance(INSIDE, [m])
    assert r.distance == 0.0


def test_inside_out_mesh_is_reoriented():
    with pytest.warns(OpahWarning, match="12 of the 12 faces"):
        m = Mesh(BOX.vertices, BOX.faces[:, ::-1])
    assert m.solid and opah.clearance(INSIDE, [m]).distance == 0.0


def test_consistent_closed_mesh_gives_no_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        m = Mesh(BOX.vertices, BOX.faces)
    assert m.solid
    np.testing.assert_array_equal(m.faces, BOX.faces)


def test_open_mesh_warns_and_is_a_surface():
    with pytest.warns(OpahWarning, match=r"not closed \(3 edges bound only one face\)"):
        m = Mesh(BOX.vertices, BOX.faces[1:])
    assert not m.solid
    # As a surface, the curve inside is at its distance from the walls: 7.6.
    assert opah.clearance(INSIDE, [m]).distance == pytest.approx(7.6, abs=1e-9)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert not Mesh(BOX.vertices, BOX.faces[1:], solid=False).solid


def test_solid_open_mesh_is_an_error():
    with pytest.raises(OpahError, match=r"solid: the mesh is not closed .* no inside"):
        Mesh(BOX.vertices, BOX.faces[1:], solid=True)
    f = np.vstack([BOX.faces, BOX.faces[:1]])  # one face twice: its edges bound 3 faces
    with pytest.raises(OpahError, match="shared by more than two faces"):
        Mesh(BOX.vertices, f, solid=True)


def test_two_bodies_each_oriented_outward():
    other = BOX.copy()
    other.apply_translation([50.0, 0, 0])
    v = np.vstack([BOX.vertices, other.vertices])
    f = np.vstack([BOX.faces, other.faces[:, ::-1] + len(BOX.vertices)])  # 2nd inside out
    with pytest.warns(OpahWarning, match="12 of the 24 faces"):
        m = Mesh(v, f)
    far = opah.Curve(INSIDE.control_points + np.array([50.0, 0, 0]), shape=(0, 0, 0))
    assert opah.clearance(far, [m]).distance == 0.0
