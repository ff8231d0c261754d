"""Triangle-mesh files: OBJ, STL and PLY, chosen by the file's extension.

* OBJ — written here as text, coordinates with 17 significant digits, so a float64 vertex
  reads back bit for bit;
* PLY — written here as binary little-endian with ``double`` vertices and ``int`` indices
  (trimesh's own PLY exporter stores float32 vertices, which would lose precision);
* STL — written with trimesh (binary STL). The STL format itself stores float32
  coordinates and no shared vertices: a reader gets a triangle soup rounded to float32.

Every file reads back with trimesh (``trimesh.load(path, process=False)``).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from . import _atomic
from ._validate import as_array, finite
from .errors import ArrayShapeError, OpahError

FORMATS = (".obj", ".stl", ".ply")


def _check(vertices, faces) -> tuple[np.ndarray, np.ndarray]:
    v = finite(as_array(vertices, "vertices"), "vertices")
    if v.ndim != 2 or v.shape[1] != 3:
        raise ArrayShapeError(f"vertices: expected an array of shape (n, 3), got {v.shape}")
    f = np.asarray(faces)
    if f.ndim != 2 or f.shape[1] != 3 or (f.size and not np.issubdtype(f.dtype, np.integer)):
        raise ArrayShapeError(
            f"faces: expected an integer array of shape (m, 3), got {f.shape} {f.dtype}"
        )
    f = np.ascontiguousarray(f, dtype=np.int64)
    if f.size and (f.min() < 0 or f.max() >= len(v)):
        raise OpahError(f"faces: indices must lie in [0, {len(v)}), got [{f.min()}, {f.max()}]")
    return v, f


def obj_text(vertices, faces, *, comment: str | None = None) -> str:
    """The mesh as Wavefront OBJ text (``v x y z`` lines, then 1-based ``f i j k`` lines).

    Args:
        vertices: (n, 3) float64.
        faces: (m, 3) integer indices into ``vertices`` (0-based).
        comment: optional first line(s), written after ``#``.
    """
    v, f = _check(vertices, faces)
    lines = []
    if comment:
        lines += [f"# {c}" for c in comment.splitlines()]
    lines += [f"v {x:.17g} {y:.17g} {z:.17g}" for x, y, z in v.tolist()]
    lines += [f"f {a} {b} {c}" for a, b, c in (f + 1).tolist()]
    return "\n".join(lines) + "\n"


def _ply_bytes(v: np.ndarray, f: np.ndarray) -> bytes:
    header = (
        "ply\nformat binary_little_endian 1.0\ncomment written by opah\n"
        f"element vertex {len(v)}\nproperty double x\nproperty double y\nproperty double z\n"
        f"element face {len(f)}\nproperty list uchar int vertex_indices\nend_header\n"
    ).encode("ascii")
    face_rec = np.empty(len(f), dtype=[("count", "u1"), ("index", "<i4", (3,))])
    face_rec["count"] = 3
    face_rec["index"] = f
    return header + v.astype("<f8").tobytes() + face_rec.tobytes()


def write_mesh(path, vertices, faces, *, comment: str | None = None) -> Path:
    """Write a triangle mesh to ``path``; the format follows the extension (.obj/.stl/.ply).

    Args:
        path: file name (str or os.PathLike); its extension, case-insensitive, picks the format.
        vertices: (n, 3) float64.
        faces: (m, 3) integer indices (0-based).
        comment: written into OBJ files only.

    Returns:
        The path written, as a ``pathlib.Path``.

    Raises:
        OpahError naming ``path`` for an unknown extension; ImportError (with the pip command)
        when STL is asked for and trimesh is missing; OSError from the file system.
    """
    p = Path(os.fspath(path))
    ext = p.suffix.lower()
    if ext not in FORMATS:
        raise OpahError(f"path: unknown mesh format {p.suffix!r} in {str(p)!r}; expected {FORMATS}")
    v, f = _check(vertices, faces)
    if ext == ".obj":
        _atomic.write_text(p, obj_text(v, f, comment=comment))
    elif ext == ".ply":
        _atomic.write_bytes(p, _ply_bytes(v, f))
    else:
        try:
            import trimesh
        except ImportError as exc:  # pragma: no cover - trimesh ships with opah[mesh]
            raise ImportError("writing STL needs trimesh: pip install 'opah[mesh]'") from exc
        with _atomic.atomic_path(p) as tmp:
            trimesh.Trimesh(vertices=v, faces=f, process=False).export(tmp, file_type="stl")
    return p


__all__ = ["FORMATS", "obj_text", "write_mesh"]
