"""What makes a mesh solid (opah.scene.mesh_repair), case by case against the documented rule.

A zero-area face is dropped before the closedness test only when that loses no geometry: it
is a point or a segment on the other faces' vertices and edges (a T-junction counts), or the
rest is convex and the face's vertices are its own. Otherwise it stays, and the mesh is a
surface: a false "solid" would lose the segment as an obstacle (a false "clear" next to it),
a false "surface" would lose the inside.

The meshes are unions of unit cubes built here face by face (closed and outward by
construction), so every vertex, edge and the inside are known exactly; the U shape is
concave.
"""

from __future__ import annotations

import itertools
import sys
import warnings
from fractions import Fraction

import numpy as np
import pytest

from opah.errors import OpahError, OpahWarning
from opah.scene import Mesh
from opah.scene.clearance import point_clearance
from opah.scene.mesh_repair import degenerate_faces

U_CELLS = [(0, 0, 0), (1, 0, 0), (2, 0, 0), (0, 1, 0), (2, 1, 0)]  # the notch at (1, 1, 0)


def _cubes(cells, size=1.0, offset=(0.0, 0.0, 0.0)):
    """(vertices, faces, {lattice point: index}) of the union of the unit cells ``cells``,
    scaled by ``size`` and moved by ``offset``: each exposed unit square is two triangles,
    wound outward."""
    cells = set(cells)
    index: dict[tuple[int, int, int], int] = {}
    faces = []
    for c in sorted(cells):
        for axis, side in itertools.product(range(3), (0, 1)):
            nb = list(c)
            nb[axis] += 1 if side else -1
            if tuple(nb) in cells:
                continue
            u, w = (a for a in range(3) if a != axis)
            q = []
            for du, dw in ((0, 0), (1, 0), (1, 1), (0, 1)):
                p = list(c)
                p[axis] += side
                p[u] += du
                p[w] += dw
                q.append(index.setdefault(tuple(p), len(index)))
            tri = [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]
            # (e_u × e_w) is +e_axis for axes 0 and 2, −e_axis for axis 1.
            if (axis == 1) == bool(side):
                tri = [t[::-1] for t in tri]
            faces += tri
    pts = np.array(sorted(index, key=index.get), dtype=np.float64)
    return pts * size + np.asarray(offset), np.array(faces, dtype=np.int64), index


def _edges(f):
    return {tuple(sorted(e)) for t in f.tolist() for e in itertools.combinations(t, 2)}


def _solid(v, f):
    """(solid, dropped?) of Mesh(v, f), and its warnings' text."""
    with warnings.catch_warnings(record=True) as got:
        warnings.simplefilter("always")
        m = Mesh(v, f)
    text = " ".join(str(w.message) for w in got)
    return m, text


def test_zero_area_faces_are_those_with_an_exactly_zero_cross_product():
    # Small integers: the float cross product is exact, so the reference is Fraction arithmetic
    # on the coordinates. Faces over a 3×3×3 lattice (many collinear triples), some vertices
    # repeated by position, every index position repeated in turn.
    rng = np.random.default_rng(0)
    lattice = np.array(list(itertools.product(range(3), repeat=3)), dtype=np.float64)
    v = np.vstack([lattice, lattice[[4, 13]]]) * 7.0 - 5.0
    f = rng.integers(0, len(v), (3000, 3))
    f[:20, 1] = f[:20, 0]
    f[20:40, 2] = f[20:40, 1]
    f[40:60, 2] = f[40:60, 0]

    def exact_zero(t):
        a, b, c = ([Fraction(x) for x in v[i]] for i in t)
        p, q = [b[k] - a[k] for k in range(3)], [c[k] - a[k] for k in range(3)]
        cross = (p[1] * q[2] - p[2] * q[1], p[2] * q[0] - p[0] * q[2], p[0] * q[1] - p[1] * q[0])
        return all(x == 0 for x in cross)

    want = np.array([exact_zero(t) for t in f.tolist()])
    assert 100 < want.sum() < 2900
    np.testing.assert_array_equal(degenerate_faces(v, f), want)


def test_a_segment_on_a_kept_edge_is_dropped_and_any_other_kept():
    # The U is concave: a segment between two vertices that is no edge may leave it. Every
    # edge, as each of its zero-area faces, is dropped (solid); a sample of the other vertex
    # pairs keeps the face (a surface).
    v, f, _ = _cubes(U_CELLS)
    edges = _edges(f)
    for a, b in sorted(edges):
        for face in ([a, a, b], [a, b, b], [b, a, a], [b, b, a], [a, b, a]):
            m, text = _solid(v, np.vstack([f, [face]]))
            assert m.solid and "dropped 1 faces of zero area" in text, (face, text)
            assert f"e.g. {face}" in text
    others = [p for p in itertools.combinations(range(len(v)), 2) if p not in edges]
    rng = np.random.default_rng(1)
    for i in rng.choice(len(others), 40, replace=False):
        a, b = others[i]
        m, text = _solid(v, np.vstack([f, [[a, b, b]]]))
        assert not m.solid and "not closed" in text, (a, b)


def test_points_on_the_surface_are_dropped():
    # One vertex, and three distinct vertices at one position (two bodies touching at a
    # corner: the U and a cube on its corner (3, 2, 1)).
    v, f, _ = _cubes(U_CELLS)
    for i in (0, 7, len(v) - 1):
        m, text = _solid(v, np.vstack([f, [[i, i, i]]]))
        assert m.solid and "dropped 1" in text
    w, g, at = _cubes([(3, 2, 1)])
    i = _cubes(U_CELLS)[2][(3, 2, 1)]
    j = at[(3, 2, 1)] + len(v)
    vv, ff = np.vstack([v, w]), np.vstack([f, g + len(v)])
    for face in ([i, j, j], [j, i, i], [i, j, i]):
        m, text = _solid(vv, np.vstack([ff, [face]]))
        assert m.solid and "dropped 1" in text, face


@pytest.mark.parametrize("offset", [(0.0, 0.0, 0.0), (-10.0, 0.0, 0.0), (40.0, -3.0, 5.0)])
def test_a_collinear_face_is_dropped_only_along_kept_edges(offset):
    v, f, at = _cubes(U_CELLS, offset=offset)
    # Along the U's bottom edge: (0,0,0)–(1,0,0)–(2,0,0) are two kept edges (a T-junction).
    line = [at[(0, 0, 0)], at[(1, 0, 0)], at[(2, 0, 0)]]
    for face in itertools.permutations(line):
        m, text = _solid(v, np.vstack([f, [face]]))
        assert m.solid and "dropped 1" in text, face
    # Across the notch's mouth: (0,2,0)–(1,2,0) is an edge, (1,2,0)–(2,2,0) is outside the U
    # (0.5 from it at its middle), so the face is an obstacle of its own and stays.
    mouth = [at[(2, 2, 0)], at[(0, 2, 0)], at[(1, 2, 0)]]
    middle = np.array([1.5, 2.0, 0.0]) + offset
    for face in itertools.permutations(mouth):
        m, text = _solid(v, np.vstack([f, [face]]))
        assert not m.solid and "not closed" in text, face
        assert point_clearance(middle, [m]) <= 1e-9


def test_a_face_reaching_off_a_convex_mesh_is_kept():
    # A cube and a face from its corner to a vertex no other face uses, 2 above it: the rest
    # is convex, but the segment is outside it. A point on the segment has clearance 0.
    cube, f, at = _cubes([(0, 0, 0)])
    v = np.vstack([cube, [[1.0, 1.0, 3.0]]])
    top, x = at[(1, 1, 1)], len(v) - 1
    for face in ([top, top, x], [x, top, x]):
        m, text = _solid(v, np.vstack([f, [face]]))
        assert not m.solid and "not closed" in text
        assert point_clearance([1.0, 1.0, 2.0], [m]) <= 1e-9
    # A diagonal of the cube is inside it: dropped (the convex rule), also at a far offset,
    # and whatever vertices no face uses (here the one above).
    for points in (cube, cube + 1e6, v):
        m, text = _solid(points, np.vstack([f, [[at[(0, 0, 0)], top, top]]]))
        assert m.solid and "dropped 1" in text


def test_the_kernel_rule_needs_no_trimesh(monkeypatch):
    # The rule is exact arithmetic of opah's own: without trimesh a diagonal of the cube is
    # dropped as well, and a segment along an edge is dropped by the edge rule.
    v, f, at = _cubes([(0, 0, 0)])
    monkeypatch.setitem(sys.modules, "trimesh", None)
    m, text = _solid(v, np.vstack([f, [[at[(0, 0, 0)], at[(1, 1, 1)], at[(1, 1, 1)]]]]))
    assert m.solid and "dropped 1" in text
    m, text = _solid(v, np.vstack([f, [[at[(0, 0, 0)], at[(1, 0, 0)], at[(1, 0, 0)]]]]))
    assert m.solid and "dropped 1" in text


@pytest.mark.parametrize("dent", [5e-6, 1e-12])
def test_a_diagonal_over_a_dent_is_kept_however_small_the_dent(dent):
    # The cube's top as a fan around a centre dented by ``dent``: the top diagonal then lies
    # ``dent`` outside the solid (above the centre), so dropping it would lose a segment a
    # curve may touch. A tolerance in the convexity test (trimesh allows 1e-5 of the size)
    # would drop it.
    v, f, at = _cubes([(0, 0, 0)])
    top = [i for i, t in enumerate(f) if all(v[j][2] == 1.0 for j in t)]
    c00, c10, c11, c01 = (at[(0, 0, 1)], at[(1, 0, 1)], at[(1, 1, 1)], at[(0, 1, 1)])
    v = np.vstack([v, [[0.5, 0.5, 1.0 - dent]]])
    mid = len(v) - 1
    fan = [[c00, c10, mid], [c10, c11, mid], [c11, c01, mid], [c01, c00, mid]]
    f = np.vstack([np.delete(f, top, axis=0), fan])
    m, _ = _solid(v, f)
    assert m.solid  # the dented cube alone is closed and solid
    m, text = _solid(v, np.vstack([f, [[c00, c11, c11]]]))
    assert not m.solid and "not closed" in text
    assert point_clearance([0.5, 0.5, 1.0], [m]) <= 1e-9  # on the kept segment


@pytest.mark.parametrize(("size", "offset"), [(1e-3, 0.0), (1.0, 1e8), (1e-2, -1e6)])
def test_small_and_far_off_closed_meshes_are_solid_as_they_are(size, offset):
    # The signed volume is taken about each body's own centre: a cube of side 1e-3, or one
    # 1e8 from the origin, is outward as built (no repair, no warning).
    v, f, _ = _cubes(U_CELLS, size=size, offset=(offset, offset / 2, -offset))
    m, text = _solid(v, f)
    assert m.solid and text == ""
    np.testing.assert_array_equal(m.faces, f)
    inv, text = _solid(v, f[:, ::-1])
    assert inv.solid and text == (
        f"{len(f)} of the {len(f)} faces of the closed mesh were wound against their "
        "neighbours or inside out; repaired (faces reoriented with trimesh)"
    )
    np.testing.assert_array_equal(inv.faces, f)


def test_each_body_is_oriented_outward_whichever_is_inside_out():
    a, fa, _ = _cubes(U_CELLS)
    b, fb, _ = _cubes([(0, 0, 0)], offset=(10.0, 0.0, 0.0))
    v = np.vstack([a, b])
    for first, second in ((fa[:, ::-1], fb), (fa, fb[:, ::-1])):
        m, text = _solid(v, np.vstack([first, second + len(a)]))
        assert m.solid and "repaired" in text
        np.testing.assert_array_equal(m.faces, np.vstack([fa, fb + len(a)]))


def test_a_closed_mesh_of_zero_volume_is_not_solid():
    # Two triangles back to back: every edge bounds two faces, but nothing is inside.
    v = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    f = np.array([[0, 1, 2], [0, 2, 1]])
    with pytest.raises(OpahError) as err:
        Mesh(v, f)
    assert str(err.value) == (
        "faces: the closed mesh's faces are wound inconsistently and trimesh cannot repair them"
    )
    with pytest.warns(OpahWarning, match="not closed"):
        assert not Mesh(v, f[:1]).solid


def test_an_open_mesh_says_which_edges_are_open_and_which_are_shared():
    # A fin on a cube edge: that edge bounds three faces, the fin's two others one each.
    v, f, at = _cubes([(0, 0, 0)])
    v = np.vstack([v, [[0.5, -1.0, -1.0]]])
    fin = [at[(0, 0, 0)], at[(1, 0, 0)], len(v) - 1]
    m, text = _solid(v, np.vstack([f, [fin]]))
    assert not m.solid
    assert (
        "the mesh is not closed (2 edges bound only one face and 1 edges are shared by more "
        "than two faces): only its surface is an obstacle" in text
    )
    with pytest.raises(OpahError, match=r"^solid: the mesh is not closed \(2 edges .* inside$"):
        Mesh(v, np.vstack([f, [fin]]), solid=True)


def test_without_trimesh_a_misoriented_mesh_is_an_error_naming_the_extra(monkeypatch):
    v, f, _ = _cubes([(0, 0, 0)])
    monkeypatch.setitem(sys.modules, "trimesh", None)
    want = (
        "faces: the closed mesh's faces are wound inconsistently or inside out; repairing it "
        "needs trimesh (pip install 'opah[mesh]')"
    )
    with pytest.raises(OpahError) as err:
        Mesh(v, f[:, ::-1])
    assert str(err.value) == want


def test_a_repaired_mesh_keeps_its_vertex_numbering():
    # The repair reorients faces only: vertices no face uses, or two at one position, stay
    # where they are, so the faces still index the caller's vertices.
    v, f, _ = _cubes(U_CELLS)
    extra = np.vstack([[[0.5, 0.5, 0.5]], v, v[:1]])
    inv, text = _solid(extra, f[:, ::-1] + 1)
    assert inv.solid and "repaired" in text
    np.testing.assert_array_equal(inv.faces, f + 1)
