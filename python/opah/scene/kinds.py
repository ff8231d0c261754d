"""The obstacle types of a scene (docs/design.md §4).

Every coordinate is in the units of the control points; points are (3,) and point sets
(n, 3), C-contiguous float64. Solids (spheres, boxes, capsules, hulls, closed meshes) count
their inside: a curve inside one is at distance 0.

Each obstacle has ``to_dict()`` and ``Obstacle.from_dict(d)`` with the keys of a scenario
file: ``type = "point"`` (``at``), ``"sphere"`` (``center``, ``radius``), ``"box"``
(``center``, ``half_extents``, ``rotation``), ``"capsule"`` (``a``, ``b``, ``radius``),
``"hull"`` (``points``), ``"mesh"`` (``file`` or ``vertices``/``faces``, optional ``solid``),
``"cloud"`` (``points`` or ``file``).
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Mapping
from pathlib import Path
from typing import ClassVar

import numpy as np

from .._reader import FieldReader
from .._validate import MAX_COORDINATE, as_array, finite, magnitude_message, point, positive
from .._validate import points as _points
from ..errors import ArrayShapeError, DegenerateError, OpahError
from .mesh_repair import mesh_solid
from .schema import Field, check_file, plain, read_only

__all__ = [
    "OBSTACLE_KEYS",
    "Box",
    "Capsule",
    "ConvexHull",
    "Mesh",
    "Obstacle",
    "Point",
    "PointCloud",
    "Sphere",
]


class Obstacle:
    """Base class of the obstacles. Subclasses set ``TYPE`` (the scenario-file type key) and
    ``FIELDS`` (their :class:`Field` declaration, in the order the dicts list them)."""

    TYPE: ClassVar[str] = ""
    FIELDS: ClassVar[tuple[Field, ...]] = ()
    __slots__ = ()

    def _source(self) -> str | None:
        return getattr(self, "file", None)

    def to_dict(self) -> dict:
        """A dict of plain Python values (lists, floats) that :meth:`from_dict` reads back."""
        d: dict = {"type": self.TYPE}
        source = self._source()
        for f in self.FIELDS:
            if f.kind == "file":
                if source is not None:
                    d[f.name] = source
            elif source is None or not f.from_file:
                d[f.name] = plain(getattr(self, f.name))
        return d

    def _spec(self) -> dict:
        """What the Rust scene (``_core.SceneCore``) is built from: the core fields as arrays."""
        return {"type": self.TYPE, **{f.name: getattr(self, f.name) for f in self.FIELDS if f.core}}

    @staticmethod
    def from_dict(d: Mapping, base=None) -> Obstacle:
        """The obstacle a scenario-file entry describes; OpahError naming the bad key.

        Args:
            d: ``{"type": ..., fields}`` (see the module docstring).
            base: the folder a relative ``file`` is read from (the scenario file's); default
                the working directory.
        """
        if not isinstance(d, Mapping):
            raise OpahError(
                f"obstacle: expected a mapping with a 'type' key, got {type(d).__name__}"
            )
        kind = d.get("type")
        cls = _TYPES.get(kind) if isinstance(kind, str) else None
        if cls is None:
            raise OpahError(
                f"type: unknown obstacle type {kind!r}; expected one of {sorted(_TYPES)}"
            )
        keys = [f.name for f in cls.FIELDS]
        extra = sorted(set(d) - set(keys) - {"type"})
        if extra:
            raise OpahError(
                f"{extra[0]}: unknown key for an obstacle of type {kind!r}; expected {sorted(keys)}"
            )
        reader = FieldReader()
        folder = None if base is None else Path(os.fspath(base))
        # An optional field given as None (JSON null) is absent.
        given = [f for f in cls.FIELDS if f.name in d and (f.required or d[f.name] is not None)]
        values = {f.name: f.read(reader, d[f.name], folder) for f in given}
        from_file = "file" in values
        for f in cls.FIELDS:
            if f.required and f.name not in values and not (from_file and f.from_file):
                raise OpahError(f"{f.name}: missing for an obstacle of type {kind!r}")
        if from_file:
            # Exactly one source: which one would be used is not for a reader to guess.
            inline = [f.name for f in cls.FIELDS if f.from_file]
            both = [n for n in inline if n in values]
            if both:
                raise OpahError(
                    f"{both[0]}: give either 'file' or {' and '.join(map(repr, inline))}, not both"
                )
            read = getattr(cls, "from_file", None)  # the types with a "file" field have it
            if read is None:  # pragma: no cover - a declaration error, not an input error
                raise TypeError(f"{cls.__name__} declares a file field but has no from_file")
            try:
                return read(values.pop("file"), **values)
            except OpahError as exc:  # the entry's key is "file", the reader's argument "path"
                text = str(exc)
                raise type(exc)("file" + text[4:] if text.startswith("path:") else text) from None
        return cls(**values)

    def __repr__(self) -> str:
        fields = ", ".join(f"{k}={v!r}" for k, v in self.to_dict().items() if k != "type")
        return f"{type(self).__name__}({fields})"

    def __eq__(self, other) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return self.to_dict() == other.to_dict()

    __hash__ = None  # type: ignore[assignment]  # mutable-looking arrays inside: not hashable

    def __reduce__(self):
        # Pickles from the arrays (a mesh or cloud read from a file travels as its arrays,
        # not as a path another machine may not have); unpickling validates again.
        return (_rebuild, (type(self).TYPE, self._spec(), self._source()))


class Point(Obstacle):
    """A point obstacle (the paper's). ``at``: (3,)."""

    TYPE = "point"
    FIELDS = (Field("at"),)
    __slots__ = ("at",)

    def __init__(self, at):
        self.at = read_only(point(at, "at"))


class Sphere(Obstacle):
    """A solid ball: ``center`` (3,), ``radius`` > 0."""

    TYPE = "sphere"
    FIELDS = (Field("center"), Field("radius"))
    __slots__ = ("center", "radius")

    def __init__(self, center, radius: float):
        self.center = read_only(point(center, "center"))
        self.radius = positive(radius, "radius")


def _rotation(rotation) -> np.ndarray:
    """A 3×3 rotation matrix from None, a 3×3 matrix or a unit quaternion (w, x, y, z)."""
    if rotation is None:
        return np.eye(3)
    r = finite(as_array(rotation, "rotation"), "rotation")
    if r.shape == (4,):
        n = float(np.linalg.norm(r))
        if n == 0.0:
            raise OpahError("rotation: the quaternion (w, x, y, z) is zero")
        w, x, y, z = r / n
        return np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
            ]
        )
    if r.shape != (3, 3):
        raise ArrayShapeError(
            f"rotation: expected a (3, 3) matrix or a quaternion (w, x, y, z) of shape (4,), "
            f"got shape {r.shape}"
        )
    # Same tolerance as the core: admits matrices printed to about 7 digits.
    if not np.allclose(r.T @ r, np.eye(3), atol=1e-6) or np.linalg.det(r) < 0:
        raise OpahError("rotation: must be a rotation matrix (RᵀR = I, det = +1)")
    return r


class Box(Obstacle):
    """A solid box, axis-aligned or oriented.

    Args:
        center: (3,).
        half_extents: (3,), each > 0 (half the side lengths along the box's own axes).
        rotation: None (axis-aligned), a 3×3 rotation matrix R whose columns are the box's
            axes in world coordinates (a box point is center + R @ local), or a quaternion
            (w, x, y, z) (scalar first; normalised). Stored and serialised as the matrix.
    """

    TYPE = "box"
    FIELDS = (Field("center"), Field("half_extents"), Field("rotation", required=False))
    __slots__ = ("center", "half_extents", "rotation")

    def __init__(self, center, half_extents, rotation=None):
        self.center = read_only(point(center, "center"))
        h = point(half_extents, "half_extents")
        for v in h:
            positive(v, "half_extents")
        self.half_extents = read_only(h)
        self.rotation = read_only(_rotation(rotation))


class Capsule(Obstacle):
    """A solid capsule: the points within ``radius`` (> 0) of the segment ``a``–``b`` (3,)."""

    TYPE = "capsule"
    FIELDS = (Field("a"), Field("b"), Field("radius"))
    __slots__ = ("a", "b", "radius")

    def __init__(self, a, b, radius: float):
        self.a = read_only(point(a, "a"))
        self.b = read_only(point(b, "b"))
        self.radius = positive(radius, "radius")


class ConvexHull(Obstacle):
    """The solid convex hull of ``points`` (n, 3), n ≥ 4, not all coplanar."""

    TYPE = "hull"
    FIELDS = (Field("points"),)
    __slots__ = ("points",)

    def __init__(self, points):
        p = _points(points, "points")
        if p.shape[0] < 4:
            raise DegenerateError(f"points: a convex hull needs ≥ 4 points, got {p.shape[0]}")
        if np.linalg.matrix_rank(p - p.mean(axis=0), tol=1e-12 * max(np.ptp(p), 1e-300)) < 3:
            raise DegenerateError("points: the hull points are coplanar: no solid")
        self.points = read_only(p)


class Mesh(Obstacle):
    """A triangle mesh: ``vertices`` (n, 3) float64, ``faces`` (m, 3) integer indices.

    Args:
        vertices: (n, 3), n ≥ 3, finite.
        faces: (m, 3) vertex indices in [0, n), m ≥ 1; not every face may have zero area.
        solid: whether the inside counts as obstacle. Default: when the mesh is closed and
            consistently oriented (each edge shared by two faces in opposite directions).
            Otherwise only the surface is an obstacle.
        file: where the mesh was read from (kept for :meth:`to_dict`).
    """

    TYPE = "mesh"
    FIELDS = (
        Field("file", "file", required=False, core=False),
        Field("vertices", from_file=True),
        Field("faces", "indices", from_file=True),
        Field("solid", "flag", required=False),
    )
    __slots__ = ("faces", "file", "solid", "vertices")

    def __init__(self, vertices, faces, *, solid: bool | None = None, file: str | None = None):
        v = as_array(vertices, "vertices")
        if v.size == 0:
            raise DegenerateError("vertices: the mesh has no vertices")
        v = _points(v, "vertices")
        _in_range(v)
        try:
            f = np.ascontiguousarray(np.asarray(faces), dtype=np.int64)
        except (TypeError, ValueError) as exc:
            raise OpahError(f"faces: cannot be read as integer indices ({exc})") from None
        if f.size == 0:
            raise DegenerateError("faces: the mesh has no faces")
        if f.ndim != 2 or f.shape[1] != 3:
            raise ArrayShapeError(f"faces: expected an array of shape (m, 3), got {f.shape}")
        if not np.array_equal(f, np.asarray(faces)):
            raise OpahError("faces: expected integer vertex indices")
        if f.min() < 0 or f.max() >= v.shape[0]:
            raise OpahError(
                f"faces: vertex indices must lie in [0, {v.shape[0]}), got {f.min()}..{f.max()}"
            )
        area = np.linalg.norm(np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]), axis=1)
        if not np.any(area > 0):
            raise DegenerateError("faces: every face of the mesh has zero area")
        self.vertices = read_only(v)
        if solid is not None and not isinstance(solid, (bool, np.bool_)):
            raise OpahError(f"solid: expected True, False or None, got {solid!r}")
        where = "" if file is None else f"{file}: "
        f, self.solid = mesh_solid(v, f, None if solid is None else bool(solid), where)
        f = f.copy()
        f.flags.writeable = False
        self.faces = f
        self.file = None if file is None else str(file)

    @classmethod
    def from_file(cls, path, *, solid: bool | None = None) -> Mesh:
        """A mesh read with trimesh from an STL, OBJ or PLY file (or any format trimesh reads).

        The file is checked like inline arrays (a NaN vertex is refused, not dropped), its
        equal vertices merged (STL repeats each shared corner), then the mesh is checked as
        :class:`Mesh` checks it: faces of zero area dropped when the mesh is closed without
        them, a closed mesh solid.

        Raises:
            MissingFileError (an OpahError and a FileNotFoundError): no such file.
            OpahError (a ValueError): an unknown format, an unreadable, corrupt or empty
                mesh, a non-finite vertex; the message names the file.
        """
        p = check_file(path, "path")
        try:
            import trimesh
        except ImportError:  # pragma: no cover - trimesh is an optional extra
            raise OpahError(
                "path: reading mesh files needs trimesh (pip install 'opah[mesh]')"
            ) from None
        ext = p.suffix.lower().lstrip(".")
        if ext not in trimesh.available_formats():
            raise OpahError(f"path: {p}: unknown mesh format {p.suffix!r} (use STL, OBJ or PLY)")
        if ext == "stl":
            check_stl(p)
        try:
            # Unprocessed: trimesh's processing drops NaN vertices silently; a file is
            # checked like inline arrays, then its duplicate vertices are merged.
            mesh = trimesh.load(str(p), force="mesh", process=False)
        except Exception as exc:
            # An ImportError here is trimesh guessing a text encoding, not a missing extra.
            why = "" if isinstance(exc, ImportError) else f": {type(exc).__name__}: {exc}"
            raise OpahError(
                f"path: {p}: cannot read the mesh (not a valid {ext.upper()} file{why})"
            ) from None
        verts = np.asarray(getattr(mesh, "vertices", np.empty((0, 3))), dtype=np.float64)
        faces = np.asarray(getattr(mesh, "faces", np.empty((0, 3))), dtype=np.int64)
        if verts.size == 0 or faces.size == 0:
            raise DegenerateError(f"path: {p}: the file holds no triangles")
        try:
            # Before the merge reorders them, so that an entry is named by its row in the file.
            finite(verts, "vertices")
            _in_range(verts)
        except OpahError as exc:
            raise type(exc)(f"path: {p}: {exc}") from None
        # Equal vertices merged exactly (an STL repeats each shared corner bit for bit);
        # trimesh's merge rounds to 1e-8 through int64, which overflows beyond ~1e10.
        verts, inverse = np.unique(verts, axis=0, return_inverse=True)
        faces = inverse.reshape(-1)[faces]
        try:
            return cls(verts, faces, solid=solid, file=str(p))
        except OpahError as exc:
            raise type(exc)(f"path: {p}: {exc}") from None

    def __repr__(self) -> str:
        src = f"file={self.file!r}" if self.file else f"{len(self.vertices)} vertices"
        return f"Mesh({src}, {len(self.faces)} faces, solid={self.solid})"


def _in_range(v: np.ndarray) -> None:
    """The core's magnitude check of (n, 3) vertices, here so that a mesh file's error names
    the file and the entry (the first beyond :data:`MAX_COORDINATE`)."""
    big = np.argwhere(np.abs(v) > MAX_COORDINATE)
    if len(big):
        i, j = (int(x) for x in big[0])
        raise OpahError(f"vertices[{i}, {j}] {magnitude_message(float(v[i, j]))}")


def check_stl(p: Path) -> None:
    """OpahError unless ``p`` looks like an STL file: ASCII ("solid" and text) or binary
    (80-byte header, a triangle count n, then exactly 50 n bytes)."""
    size = p.stat().st_size
    with open(p, "rb") as fh:
        head = fh.read(84)
    if head[:5].lower() == b"solid" and all(b < 128 for b in head):
        return  # ASCII: trimesh's parser says what is wrong inside
    if size < 84:
        raise OpahError(f"path: {p}: not an STL file ({size} bytes; a binary STL has at least 84)")
    n = int.from_bytes(head[80:84], "little")
    if 84 + 50 * n != size:
        raise OpahError(
            f"path: {p}: not an STL file (a binary STL of {n} triangles has {84 + 50 * n} "
            f"bytes, this file {size}; an ASCII STL starts with 'solid')"
        )


class PointCloud(Obstacle):
    """Many points forming one obstacle (10^4–10^6 points are fine): ``points`` (n, 3), n ≥ 1.

    The scene keeps each point as a leaf of its hierarchy, so only points near the curve cost.
    """

    TYPE = "cloud"
    FIELDS = (Field("file", "file", required=False, core=False), Field("points", from_file=True))
    __slots__ = ("file", "points")

    def __init__(self, points, *, file: str | None = None):
        p = as_array(points, "points")
        if p.size == 0:
            raise DegenerateError("points: the point cloud is empty")
        self.points = read_only(_points(p, "points"))
        self.file = None if file is None else str(file)

    @classmethod
    def from_file(cls, path) -> PointCloud:
        """Points from a .npy file ((n, 3) array), a text file (.xyz/.txt/.csv: x y z per
        line; commas or whitespace) or any point/mesh format trimesh reads (its vertices).
        MissingFileError (also a FileNotFoundError) for a missing file, OpahError naming
        the file otherwise."""
        p = check_file(path, "path")
        ext = p.suffix.lower()
        try:
            if ext == ".npy":
                pts = np.load(p, allow_pickle=False)
            elif ext in (".xyz", ".txt", ".csv"):
                with open(p) as fh:
                    text = fh.read().replace(",", " ")
                with warnings.catch_warnings():  # an empty file: the error below says it
                    warnings.simplefilter("ignore", UserWarning)
                    pts = np.loadtxt(text.splitlines(), dtype=np.float64, ndmin=2)
            else:
                import trimesh

                if ext.lstrip(".") not in trimesh.available_formats():
                    raise OpahError(f"path: {p}: unknown point-cloud format {p.suffix!r}")
                # Unprocessed: processing would drop NaN vertices instead of refusing them.
                pts = np.asarray(trimesh.load(str(p), process=False).vertices)  # type: ignore[attr-defined]
        except OpahError:
            raise
        except Exception as exc:
            raise OpahError(
                f"path: {p}: cannot read points ({type(exc).__name__}: {exc})"
            ) from None
        try:
            return cls(pts, file=str(p))
        except OpahError as exc:
            raise type(exc)(f"path: {p}: {exc}") from None

    def __repr__(self) -> str:
        src = f"file={self.file!r}" if self.file else f"{len(self.points)} points"
        return f"PointCloud({src})"


_TYPES: dict[str, type[Obstacle]] = {
    c.TYPE: c for c in (Point, Sphere, Box, Capsule, ConvexHull, Mesh, PointCloud)
}

#: The keys each obstacle type takes in a scenario file besides "type" (from the ``FIELDS``).
OBSTACLE_KEYS: dict[str, set[str]] = {k: {f.name for f in c.FIELDS} for k, c in _TYPES.items()}


def _rebuild(kind: str, spec: dict, file: str | None) -> Obstacle:
    """Unpickles an obstacle from its array spec (see Obstacle.__reduce__): a mesh or cloud
    read from a file comes back from its arrays, keeping the file's name."""
    fields = {k: v for k, v in spec.items() if k != "type"}
    if file is not None:
        fields["file"] = file
    return _TYPES[kind](**fields)
