"""How an obstacle type declares its fields (:class:`Field`), and the small conversions the
obstacle classes share: read-only float64 arrays, plain values for dicts, checked file paths.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._reader import FieldReader
from ..errors import MissingFileError, OpahError

__all__ = ["Field"]


def read_only(arr: np.ndarray) -> np.ndarray:
    arr = np.ascontiguousarray(arr, dtype=np.float64).copy()
    arr.flags.writeable = False
    return arr


@dataclass(frozen=True)
class Field:
    """One field of an obstacle type: its key in scenario files and dicts, and how it is read.

    The obstacle classes declare their fields once (``FIELDS``); that declaration drives
    reading a scenario entry (:meth:`Obstacle.from_dict`: unknown and missing keys, strict
    types), writing it (:meth:`Obstacle.to_dict`) and the spec the Rust scene is built from.
    The constructors check the values (shapes, signs, degeneracy); Rust checks them again.

    Attributes:
        name: the key, also the constructor's argument and the attribute.
        kind: "numbers" (a number or nested lists of numbers: coordinates, radii, matrices),
            "indices" (nested lists of integers: mesh faces), "flag" (true or false) or
            "file" (a path, relative to the scenario file).
        required: whether an entry must give it.
        core: whether the Rust scene takes it.
        from_file: whether a "file" key gives it instead (the mesh's vertices and faces, the
            cloud's points): then the entry need not give it, and :meth:`Obstacle.to_dict`
            of an obstacle read from a file writes the file, not the arrays.
    """

    name: str
    kind: str = "numbers"
    required: bool = True
    core: bool = True
    from_file: bool = False

    def read(self, reader: FieldReader, value, base: Path | None):
        """The value of this field in an entry, strictly typed (see :class:`FieldReader`)."""
        if self.kind == "flag":
            return reader.flag(value, self.name)
        if self.kind == "file":
            name = reader.text(value, self.name, "a file name")
            # A mesh or cloud file is relative to the scenario file that names it.
            return name if base is None else str((base / name).resolve())
        arr = reader.numbers(value, self.name, integer=self.kind == "indices")
        return arr.item() if arr.ndim == 0 else arr


def plain(value):
    return value.tolist() if isinstance(value, np.ndarray) else value


def check_file(path, name: str) -> Path:
    p = Path(os.fspath(path))
    if not p.exists():
        raise MissingFileError(f"{name}: no such file: {p}")
    if not p.is_file():
        raise OpahError(f"{name}: {p} is not a file")
    return p
