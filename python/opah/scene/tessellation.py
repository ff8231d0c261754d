"""Obstacles as drawable geometry: points, or triangle meshes of the solids.

One tessellation shared by the matplotlib figures (:mod:`opah.plot`) and the HTML report
(:mod:`opah.report`), so both draw the same shapes.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull

from ..errors import OpahError
from . import kinds as ob

__all__ = ["obstacle_geometry"]


def _uv_sphere(center, radius, n=12):
    u = np.linspace(0, 2 * np.pi, 2 * n + 1)[:-1]
    w = np.linspace(0, np.pi, n + 1)
    uu, ww = np.meshgrid(u, w)
    pts = np.stack([np.cos(uu) * np.sin(ww), np.sin(uu) * np.sin(ww), np.cos(ww)], axis=-1).reshape(
        -1, 3
    )
    m = len(u)
    faces = []
    for i in range(n):
        for j in range(m):
            a, b = i * m + j, i * m + (j + 1) % m
            c, d = a + m, b + m
            faces += [(a, c, d), (a, d, b)]
    return np.asarray(center) + radius * pts, np.asarray(faces, dtype=np.int64)


def _capsule(a, b, radius, n=12):
    """A capsule as a sphere whose two hemispheres are moved to the segment ends."""
    v, f = _uv_sphere((0, 0, 0), radius, n)
    axis = np.asarray(b, float) - np.asarray(a, float)
    length = float(np.linalg.norm(axis))
    z = axis / length if length > 0 else np.array([0.0, 0.0, 1.0])
    x = np.cross(z, [1.0, 0.0, 0.0])
    if np.linalg.norm(x) < 1e-6:
        x = np.cross(z, [0.0, 1.0, 0.0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    rot = np.stack([x, y, z], axis=1)
    v = v @ rot.T  # sphere's local z is the capsule's axis
    top = v @ z >= 0
    v = v + np.where(top[:, None], np.asarray(b, float), np.asarray(a, float))
    return v, f


def _box(center, half, rotation):
    s = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], dtype=float)
    v = np.asarray(center) + (s * np.asarray(half)) @ np.asarray(rotation).T
    # Corners indexed by bits (x, y, z); two triangles per face.
    faces = [
        (0, 1, 3),
        (0, 3, 2),
        (4, 6, 7),
        (4, 7, 5),
        (0, 4, 5),
        (0, 5, 1),
        (2, 3, 7),
        (2, 7, 6),
        (0, 2, 6),
        (0, 6, 4),
        (1, 5, 7),
        (1, 7, 3),
    ]
    return v, np.asarray(faces, dtype=np.int64)


def obstacle_geometry(obstacle, max_points: int = 20_000) -> tuple:
    """Something to draw for one obstacle of :mod:`opah.scene`.

    Returns:
        ``("points", pts)`` with pts (n, 3) for a Point or a PointCloud (a cloud is thinned
        to at most ``max_points`` evenly spaced points), or ``("mesh", vertices (n, 3),
        faces (m, 3) int64)`` for the solids (spheres and capsules as 12-segment UV spheres,
        boxes with their rotation, convex hulls via scipy's ConvexHull, meshes as given).
    """
    if isinstance(obstacle, ob.Point):
        return ("points", np.asarray(obstacle.at, float)[None, :])
    if isinstance(obstacle, ob.PointCloud):
        p = np.asarray(obstacle.points)
        step = max(1, -(-len(p) // max_points))
        return ("points", p[::step])
    if isinstance(obstacle, ob.Sphere):
        return ("mesh", *_uv_sphere(obstacle.center, obstacle.radius))
    if isinstance(obstacle, ob.Capsule):
        return ("mesh", *_capsule(obstacle.a, obstacle.b, obstacle.radius))
    if isinstance(obstacle, ob.Box):
        return ("mesh", *_box(obstacle.center, obstacle.half_extents, obstacle.rotation))
    if isinstance(obstacle, ob.ConvexHull):
        p = np.asarray(obstacle.points)
        return ("mesh", p, np.asarray(ConvexHull(p).simplices, dtype=np.int64))
    if isinstance(obstacle, ob.Mesh):
        return ("mesh", np.asarray(obstacle.vertices), np.asarray(obstacle.faces))
    raise OpahError(f"obstacle: cannot draw an object of type {type(obstacle).__name__}")
