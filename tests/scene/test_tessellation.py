"""What the figures and the report draw for each obstacle (``obstacle_geometry``), against
the obstacle itself: a sphere's and a capsule's vertices on its surface (numpy distances),
a box's corners from its rotation and its closed mesh's volume 8·hx·hy·hz (trimesh), a
hull's volume that of the points' convex solid, a cloud thinned evenly."""

from __future__ import annotations

import numpy as np
import pytest

from opah.errors import OpahError
from opah.scene import Box, Capsule, ConvexHull, Mesh, Point, PointCloud, Sphere
from opah.scene.tessellation import obstacle_geometry

trimesh = pytest.importorskip("trimesh")


def _closed(v, f):
    """trimesh's mesh with coincident vertices merged (a UV sphere repeats its poles)."""
    m = trimesh.Trimesh(v, f, process=True)
    m.update_faces(m.nondegenerate_faces())
    return m


def _segment_distance(p, a, b):
    d = b - a
    t = np.clip((p - a) @ d / (d @ d), 0.0, 1.0) if d @ d > 0 else np.zeros(len(p))
    return np.linalg.norm(p - (a + t[:, None] * d), axis=1)


def test_a_sphere_is_a_closed_12_segment_uv_sphere_on_its_surface():
    c, r = np.array([1.0, -2.0, 3.0]), 0.7
    kind, v, f = obstacle_geometry(Sphere(c, r))
    assert kind == "mesh" and f.dtype == np.int64
    # 13 rings of 24 vertices (poles repeated), two triangles per cell of 12 × 24.
    assert v.shape == (13 * 24, 3) and f.shape == (2 * 12 * 24, 3)
    np.testing.assert_allclose(np.linalg.norm(v - c, axis=1), r, rtol=1e-14)
    np.testing.assert_allclose(v[:, 2].max(), c[2] + r, rtol=1e-14)  # the poles
    np.testing.assert_allclose(v[:, 2].min(), c[2] - r, rtol=1e-14)
    m = _closed(v, f)
    assert m.is_watertight
    # Inscribed in the ball, and containing the ball shrunk by the facets' sagitta
    # (cos(π/12) per direction): its volume lies between the two balls'.
    ball = 4 / 3 * np.pi * r**3
    assert np.cos(np.pi / 12) ** 3 * ball < abs(m.volume) < ball
    np.testing.assert_allclose(m.centroid, c, atol=1e-12)


@pytest.mark.parametrize(
    ("a", "b"),
    [
        ([0.0, 0.0, 0.0], [1.0, 2.0, 2.0]),  # a general axis
        ([1.0, 1.0, 1.0], [4.0, 1.0, 1.0]),  # along x: the other helper axis
        ([2.0, 0.0, 1.0], [2.0, 0.0, 1.0]),  # a = b: a sphere
        ([1.0, 1.0, 1.0], [1.0, 1.5, 1.0]),  # short (0.5) and along y
    ],
)
def test_a_capsules_vertices_are_at_its_radius_from_its_segment(a, b):
    a, b, r = np.asarray(a), np.asarray(b), 0.4
    kind, v, f = obstacle_geometry(Capsule(a, b, r))
    assert kind == "mesh" and v.shape == (13 * 24, 3)  # the sphere's 12 segments
    np.testing.assert_allclose(_segment_distance(v, a, b), r, rtol=1e-12)
    # Both caps reach r beyond the ends along the axis.
    axis = b - a
    z = axis / np.linalg.norm(axis) if axis @ axis > 0 else np.array([0.0, 0.0, 1.0])
    s = (v - a) @ z
    np.testing.assert_allclose([s.min(), s.max()], [-r, np.linalg.norm(axis) + r], atol=1e-12)
    m = _closed(v, f)
    assert m.is_watertight
    length = float(np.linalg.norm(axis))
    solid = 4 / 3 * np.pi * r**3 + np.pi * r**2 * length
    assert np.cos(np.pi / 12) ** 3 * solid < abs(m.volume) < solid


def test_a_rotated_boxs_corners_and_closed_volume():
    w, x, y, z = 0.9, 0.1, -0.3, 0.2
    box = Box([1.0, 2.0, -1.0], [0.5, 1.5, 0.25], rotation=(w, x, y, z))
    kind, v, f = obstacle_geometry(box)
    assert kind == "mesh" and f.shape == (12, 3)
    rot = box.rotation
    corners = np.array(
        [[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], dtype=float
    ) * np.array([0.5, 1.5, 0.25])
    np.testing.assert_allclose(v, np.array([1.0, 2.0, -1.0]) + corners @ rot.T, atol=1e-14)
    m = trimesh.Trimesh(v, f, process=False)
    assert m.is_watertight and m.is_winding_consistent
    assert abs(m.volume) == pytest.approx(8 * 0.5 * 1.5 * 0.25, rel=1e-12)
    # Every face lies on one of the six planes of the box (a corner of each face, in the
    # box frame, has one coordinate at ± its half extent shared by all three).
    local = (v - np.array([1.0, 2.0, -1.0])) @ rot
    for tri in f:
        shared = np.all(np.isclose(local[tri], local[tri][0], atol=1e-12), axis=0)
        assert shared.sum() == 1


def test_a_hull_is_the_convex_solid_of_its_points():
    cube = np.array([[i, j, k] for i in (0, 2) for j in (0, 2) for k in (0, 2)], dtype=float)
    pts = np.vstack([cube, [[1.0, 1.0, 1.0], [0.5, 1.5, 1.0]]])  # two points inside
    kind, v, f = obstacle_geometry(ConvexHull(pts))
    assert kind == "mesh" and f.dtype == np.int64
    np.testing.assert_array_equal(v, pts)
    assert not np.isin([8, 9], f).any()  # the inner points are no vertices of the hull
    # scipy orients its simplices arbitrarily (a drawing does not care): oriented here.
    m = trimesh.Trimesh(v, f, process=False)
    m.fix_normals()
    assert m.is_watertight and abs(m.volume) == pytest.approx(8.0, rel=1e-12)


def test_points_clouds_and_meshes_are_drawn_as_given():
    kind, p = obstacle_geometry(Point([1.0, 2.0, 3.0]))
    assert kind == "points"
    np.testing.assert_array_equal(p, [[1.0, 2.0, 3.0]])
    verts = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    faces = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    kind, v, f = obstacle_geometry(Mesh(verts, faces))
    assert kind == "mesh"
    np.testing.assert_array_equal(v, verts)
    np.testing.assert_array_equal(f, faces)


@pytest.mark.parametrize(("n", "step"), [(10, 1), (20_000, 1), (20_001, 2), (50_001, 3)])
def test_a_cloud_is_thinned_to_at_most_max_points_evenly(n, step):
    pts = np.column_stack([np.arange(n, dtype=float), np.zeros(n), np.zeros(n)])
    kind, p = obstacle_geometry(PointCloud(pts))
    assert kind == "points"
    # The least even step that keeps at most 20 000: every step-th point from the first.
    np.testing.assert_array_equal(p, pts[::step])
    assert len(p) <= 20_000
    kind, p = obstacle_geometry(PointCloud(pts), max_points=7)
    assert len(p) <= 7 and len(p) == -(-n // -(-n // 7))


def test_an_object_that_is_no_obstacle_is_named():
    with pytest.raises(OpahError) as e:
        obstacle_geometry(object())
    assert str(e.value) == "obstacle: cannot draw an object of type object"
