"""The closedness and winding checks of a triangle mesh, and its repair with trimesh.

Vertices are (n, 3) float64, faces (m, 3) integer vertex indices.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from ..errors import OpahError, warn_caller


def closed_oriented(faces: np.ndarray) -> bool:
    """Every directed edge appears once and its reverse once: closed, consistently oriented."""
    e = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    n = int(faces.max()) + 1
    fwd = e[:, 0].astype(np.int64) * n + e[:, 1]
    rev = e[:, 1].astype(np.int64) * n + e[:, 0]
    fwd_sorted = np.sort(fwd)
    if np.any(fwd_sorted[1:] == fwd_sorted[:-1]):
        return False
    return bool(np.array_equal(fwd_sorted, np.sort(rev)))


def degenerate_faces(v: np.ndarray, f: np.ndarray) -> np.ndarray:
    """(m,) bool: faces of zero area — a repeated vertex index, or vertices that coincide
    or lie on one line (their cross product is exactly zero)."""
    repeated = (f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 0] == f[:, 2])
    cross = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    return repeated | ~np.any(cross != 0, axis=1)


def _covered(v: np.ndarray, face: np.ndarray, used: set, edges: set) -> bool:
    """Whether a zero-area face (a point or a segment) lies on the kept faces' vertices
    ``used`` and edges ``edges`` (sorted index pairs), so that dropping it loses no geometry."""
    ids = list(dict.fromkeys(face.tolist()))
    if not all(i in used for i in ids):
        return False
    pts = v[ids]
    span = [(a, b) for a in range(len(ids)) for b in range(a + 1, len(ids))]
    if not span:  # one point: a vertex of the kept surface
        return True
    far = max(span, key=lambda ab: float(np.linalg.norm(pts[ab[0]] - pts[ab[1]])))
    if float(np.linalg.norm(pts[far[0]] - pts[far[1]])) == 0.0:
        return True  # every vertex at one point, which the kept surface has
    a, b = ids[far[0]], ids[far[1]]
    if tuple(sorted((a, b))) in edges:
        return True
    mid = [i for i in ids if i not in (a, b)]  # a T-junction: a–c and c–b both kept edges
    return bool(mid) and all(tuple(sorted(e)) in edges for e in ((a, mid[0]), (mid[0], b)))


def _in_kernel(v: np.ndarray, f: np.ndarray, ids) -> bool:
    """Whether the points ``v[ids]`` lie on or behind the plane of every face of the closed,
    consistently wound surface ``f`` (outward by the sign of its volume), in exact arithmetic.

    That set of points, the surface's kernel, is convex and inside the solid, so a segment
    between two of them is inside too. It is the whole solid when the solid is convex. A
    float test filters each sign (|n·(p − a)| above 1e-14 × its permanent is far beyond
    the rounding of its differences and products); near zero it is settled with fractions.
    """
    if not closed_oriented(f):
        return False
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    volume = float(np.einsum("ij,ij->", a, np.cross(b, c)))  # 6 × the signed volume
    if not (np.isfinite(volume) and abs(volume) > 0.0):
        return False
    outward = 1.0 if volume > 0 else -1.0
    u, w = b - a, c - a
    n = np.cross(u, w)
    # The permanent of n: |u_y w_z| + |u_z w_y| for n_x, and so on.
    nabs = np.abs(u[:, [1, 2, 0]] * w[:, [2, 0, 1]]) + np.abs(u[:, [2, 0, 1]] * w[:, [1, 2, 0]])
    for i in ids:
        d = v[i] - a
        side = outward * np.einsum("ij,ij->i", n, d)
        bound = 1e-14 * np.einsum("ij,ij->i", nabs, np.abs(d))
        if np.any(side > bound):
            return False
        for k in np.flatnonzero(np.abs(side) <= bound):
            if outward * _exact_side(v[f[k, 0]], v[f[k, 1]], v[f[k, 2]], v[i]) > 0:
                return False
    return True


def _exact_side(a, b, c, p) -> Fraction:
    """(b − a) × (c − a) · (p − a), exactly (each float is a fraction)."""
    a, b, c, p = ([Fraction(float(x)) for x in q] for q in (a, b, c, p))
    u = [b[i] - a[i] for i in range(3)]
    w = [c[i] - a[i] for i in range(3)]
    d = [p[i] - a[i] for i in range(3)]
    n = (u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0])
    return n[0] * d[0] + n[1] * d[1] + n[2] * d[2]


def drop_degenerate(v: np.ndarray, f: np.ndarray) -> np.ndarray | None:
    """The faces without the zero-area ones, when there are some and the rest is closed and
    dropping them loses nothing: each is a point or segment on the other faces' vertices
    and edges, or its vertices are the rest's and lie in the rest's kernel (on or behind
    every face's plane, exactly: a convex solid's vertices all do), so it is inside.
    None otherwise.

    Exported STL and OBJ files often hold such faces; left in, they make a closed mesh
    look open (their edges pair with nothing), so its inside would not count.
    """
    bad = degenerate_faces(v, f)
    if not bad.any() or bad.all():
        return None
    kept = f[~bad]
    if not closed_oriented_or_flipped(kept):
        return None
    used = set(np.unique(kept).tolist())
    edges = {
        tuple(sorted(e))
        for e in np.concatenate([kept[:, [0, 1]], kept[:, [1, 2]], kept[:, [2, 0]]]).tolist()
    }
    lost = [i for i in np.flatnonzero(bad) if not _covered(v, f[i], used, edges)]
    ends = sorted({int(j) for i in lost for j in f[i]})
    if lost and not (used.issuperset(ends) and _in_kernel(v, kept, ends)):
        # A segment joining two far vertices may pass outside a concave solid, and one to a
        # vertex of no other face may reach outside any solid.
        return None
    return kept


def closed_oriented_or_flipped(faces: np.ndarray) -> bool:
    """Every edge bounds exactly two faces (however they are wound)."""
    e = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    _, counts = np.unique(e, axis=0, return_counts=True)
    return bool(np.all(counts == 2))


def mesh_solid(v: np.ndarray, f: np.ndarray, solid: bool | None, where: str):
    """(faces, solid) after checking the mesh's closedness and winding.

    Faces of zero area are dropped first when that loses no geometry
    (:func:`drop_degenerate`): a mesh closed without them is solid.

    A mesh is closed when every edge bounds exactly two faces. A closed mesh whose faces are
    wound inconsistently or inside out is repaired with trimesh (``fix_normals`` per body:
    the orientation of a closed 2-manifold is determined by any one face, so the repair is
    unambiguous) and a warning says how many faces changed. ``solid=None`` makes a closed
    mesh solid and an open one a surface (with a warning naming the open edges);
    ``solid=True`` on an open mesh is an error: it has no inside.
    """
    if solid is False:
        return f, False
    kept = drop_degenerate(v, f)
    if kept is not None:
        first = f[degenerate_faces(v, f)][0].tolist()
        warn_caller(
            f"{where}dropped {len(f) - len(kept)} faces of zero area (repeated or collinear "
            f"vertices, e.g. {first}); the mesh is closed without them, so it is solid"
        )
        f = kept
    e = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    _, counts = np.unique(e, axis=0, return_counts=True)
    open_edges, shared = int(np.sum(counts == 1)), int(np.sum(counts > 2))
    if open_edges or shared:
        what = []
        if open_edges:
            what.append(f"{open_edges} edges bound only one face")
        if shared:
            what.append(f"{shared} edges are shared by more than two faces")
        detail = f"the mesh is not closed ({' and '.join(what)})"
        if solid:
            raise OpahError(f"solid: {where}{detail}, so it has no inside")
        warn_caller(
            f"{where}{detail}: only its surface is an obstacle (pass solid=False to say so)"
        )
        return f, False
    if closed_oriented(f) and outward(v, f):
        return f, True
    try:
        import trimesh
    except ImportError:  # pragma: no cover - trimesh is an optional extra
        raise OpahError(
            f"faces: {where}the closed mesh's faces are wound inconsistently or inside out; "
            "repairing it needs trimesh (pip install 'opah[mesh]')"
        ) from None
    # Copies: trimesh may reorder the arrays it is given in place.
    t = trimesh.Trimesh(vertices=v.copy(), faces=f.copy(), process=False)
    trimesh.repair.fix_normals(t, multibody=True)
    fixed = np.ascontiguousarray(t.faces, dtype=np.int64)
    if not (closed_oriented(fixed) and outward(v, fixed)):
        raise OpahError(
            f"faces: {where}the closed mesh's faces are wound inconsistently and trimesh "
            "cannot repair them"
        )
    flipped = int(np.sum(np.any(fixed != f, axis=1)))  # fix_normals reverses faces in place
    warn_caller(
        f"{where}{flipped} of the {len(f)} faces of the closed mesh were wound against "
        "their neighbours or inside out; repaired (faces reoriented with trimesh)"
    )
    return fixed, True


def outward(v: np.ndarray, f: np.ndarray) -> bool:
    """Every connected body of an oriented closed mesh encloses a positive volume."""
    n = len(v)
    rows = np.concatenate([f[:, 0], f[:, 1], f[:, 2]])
    cols = np.concatenate([f[:, 1], f[:, 2], f[:, 0]])
    g = coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(n, n))
    _, label = connected_components(g, directed=False)
    # Signed volume by the divergence theorem, relative to each body's own centre so that
    # far-off coordinates do not cancel it away.
    body = label[f[:, 0]]
    ok = True
    for b in np.unique(body):
        fb = f[body == b]
        c = v[np.unique(fb)].mean(axis=0)
        a, bb, cc = v[fb[:, 0]] - c, v[fb[:, 1]] - c, v[fb[:, 2]] - c
        ok &= bool(np.einsum("ij,ij->i", a, np.cross(bb, cc)).sum() > 0)
    return ok
