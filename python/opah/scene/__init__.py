"""The scene: obstacles and scenes for the clearance check (docs/design.md §4).

Every coordinate is in the units of the control points; points are (3,) and point sets
(n, 3), C-contiguous float64. Solids (spheres, boxes, capsules, hulls, closed meshes) count
their inside: a curve inside one is at distance 0.

Each obstacle has ``to_dict()`` and ``Obstacle.from_dict(d)`` with the keys of a scenario
file: ``type = "point"`` (``at``), ``"sphere"`` (``center``, ``radius``), ``"box"``
(``center``, ``half_extents``, ``rotation``), ``"capsule"`` (``a``, ``b``, ``radius``),
``"hull"`` (``points``), ``"mesh"`` (``file`` or ``vertices``/``faces``, optional ``solid``),
``"cloud"`` (``points`` or ``file``).

The modules: :mod:`~.kinds` (the obstacle types), :mod:`~.schema` (how a type declares its
fields), :mod:`~.mesh_repair` (closedness and winding of meshes), :mod:`~.scene`
(:class:`Scene`), :mod:`~.clearance` (certified clearance of curves), :mod:`~.tessellation`
(triangles of the obstacles, for the plots).

Example:
    >>> from opah.scene import Point, Sphere, Scene
    >>> scene = Scene([Point([1, 2, 3]), Sphere([0, 0, 0], 0.5)])
    >>> len(scene)
    2
"""

from .kinds import (
    OBSTACLE_KEYS,
    Box,
    Capsule,
    ConvexHull,
    Mesh,
    Obstacle,
    Point,
    PointCloud,
    Sphere,
)
from .scene import Scene, as_scene
from .schema import Field

__all__ = [
    "OBSTACLE_KEYS",
    "Box",
    "Capsule",
    "ConvexHull",
    "Field",
    "Mesh",
    "Obstacle",
    "Point",
    "PointCloud",
    "Scene",
    "Sphere",
    "as_scene",
]
