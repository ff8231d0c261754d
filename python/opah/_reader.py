"""The strict, typed reader of files and of their values (scenarios, obstacles, plan results).

One reader of text files (:func:`read_text_file`: strict UTF-8, at most
:data:`MAX_FILE_BYTES`, no NUL) and one of values, for every file format: TOML/JSON scenarios
and their obstacles (:mod:`opah.scenario`, :mod:`opah.scene`) and result files
(:mod:`opah.planning.codec`).
Every error names the file (``where``, when known) and the field path (``obstacles[2].at[0]``,
``pair.op``): ``"{where}: {field}: {message}"``. A boolean is never a number, a string never
a number, and only int values are indices.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from ._validate import first_non_finite
from .errors import OpahError

__all__ = ["MAX_FILE_BYTES", "FieldReader", "file_size", "is_number", "read_text_file"]

#: The largest text file read (a scenario, a plan result): meshes and clouds have their own.
MAX_FILE_BYTES = 256 * 2**20


def file_size(n: float) -> str:
    """``n`` bytes for a message: "1.5 MiB"."""
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if n < 1024 or unit == "PiB":
            return f"{n:.1f} {unit}"
        n /= 1024
    return f"{n:.1f} PiB"  # pragma: no cover


def read_text_file(
    path, kind: str, *, error: type[OpahError] = OpahError, size_hint: str = ""
) -> str:
    """The text of ``path``, a UTF-8 file of at most :data:`MAX_FILE_BYTES` without NUL.

    Args:
        path: the file.
        kind: what it should be, for the messages ("scenario", "result").
        error: the exception class raised (an OpahError subclass).
        size_hint: words added to the message of a file too large ("; put meshes ...").

    Raises:
        ``error`` naming the file: missing or unreadable, too large, not UTF-8 (the first bad
        byte and its offset), or holding NUL bytes. The size is checked before reading.
    """
    p = Path(path)
    if not p.is_file():
        why = "a folder, not a file" if p.is_dir() else "no such file"
        raise error(f"{p}: cannot read the {kind} file ({why})")
    try:
        size = p.stat().st_size
        if size > MAX_FILE_BYTES:
            raise error(
                f"{p}: {file_size(size)} is too large for a {kind} file (at most "
                f"{file_size(MAX_FILE_BYTES)}{size_hint})"
            )
        raw = p.read_bytes()
    except OSError as exc:
        raise error(f"{p}: cannot read the {kind} file ({exc.strerror})") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(
            f"{p}: not a {kind} file (not UTF-8 text: byte 0x{raw[exc.start]:02x} at offset "
            f"{exc.start})"
        ) from None
    if "\x00" in text:
        raise error(f"{p}: not a {kind} file (not text: it holds NUL bytes)")
    return text


def is_number(x) -> bool:
    """A Python or numpy int or float; ``bool`` (an int subclass) is not a number."""
    return isinstance(x, (int, float, np.integer, np.floating)) and not isinstance(
        x, (bool, np.bool_)
    )


def show_number(x) -> str:
    """A number for a message; an integer of hundreds of digits by its size only."""
    text = str(x)
    return text if len(text) <= 24 else f"an integer of {len(text.lstrip('-'))} digits"


class FieldReader:
    """Reads fields of one source strictly; errors are ``error`` (an OpahError subclass).

    Args:
        where: the file (or "result", "scenario") the values come from, or None.
        error: the exception class raised (e.g. :class:`opah.errors.ScenarioError`).
    """

    def __init__(self, where: str | None = None, error: type[OpahError] = OpahError):
        self.where = where
        self.error = error

    def fail(self, fld: str, msg: str) -> NoReturn:
        prefix = f"{self.where}: " if self.where else ""
        raise self.error(f"{prefix}{fld}: {msg}")

    def get(self, d: Any, key: str, fld: str, required: bool = True):
        """``d[key]``; a missing required key (or ``d`` not a table) fails naming ``fld``."""
        if not isinstance(d, dict):
            self.fail(fld.rsplit(".", 1)[0], f"expected a table, got {type(d).__name__}")
        if key not in d:
            if required:
                self.fail(fld, "missing")
            return None
        return d[key]

    def number(
        self,
        v,
        fld: str,
        *,
        integer: bool = False,
        integral_float: bool = False,
        minimum: float | None = None,
        maximum: float | None = None,
    ):
        """A finite number as float (int with ``integer``), within [minimum, maximum].

        With ``integer`` only int values count, unless ``integral_float`` also admits an
        integral float such as 1e6 (TOML writes large counts so); 2.5 or 1e300 never does.
        """
        want = "an integer" if integer else "a number"
        if not is_number(v):
            self.fail(fld, f"expected {want}, got {v!r}")
        if isinstance(v, (int, np.integer)):
            if not integer:
                try:  # a Python int may exceed float64 (JSON reads 10**400 exactly)
                    float(v)
                except OverflowError:
                    self.fail(
                        fld, f"an integer of {len(str(abs(v)))} digits does not fit a float64"
                    )
        elif not math.isfinite(v):
            self.fail(fld, f"must be finite, got {v}")
        if integer:
            if isinstance(v, (float, np.floating)) and not (
                integral_float and float(v).is_integer() and abs(v) <= 2**53
            ):
                self.fail(fld, f"expected an integer, got {v!r}")
            x: float = int(v)
        else:
            x = float(v)
        if minimum is not None and x < minimum:
            self.fail(fld, f"must be ≥ {minimum}, got {show_number(x)}")
        if maximum is not None and x > maximum:
            self.fail(fld, f"must be ≤ {maximum}, got {show_number(x)}")
        return x

    def numbers(
        self, value, fld: str, *, shape=None, integer: bool = False, want: str = "numbers"
    ) -> np.ndarray:
        """``value`` (nested lists of numbers, or a numeric array) as an array, strictly typed.

        Booleans and strings are never numbers; with ``integer`` only int values count (a
        float such as 1.0 or 0.7 is not an index). Errors name the first bad entry.
        """
        if isinstance(value, np.ndarray):
            kind = value.dtype.kind
            if kind not in ("iu" if integer else "iuf"):
                self.fail(fld, f"expected {want}, got an array of dtype {value.dtype}")
            arr = value
        else:

            def walk(v, path):
                if isinstance(v, (list, tuple)):
                    return [walk(x, f"{path}[{i}]") for i, x in enumerate(v)]
                ok = is_number(v) and (not integer or isinstance(v, (int, np.integer)))
                if not ok:
                    self.fail(
                        path, f"expected {'an integer' if integer else 'a number'}, got {v!r}"
                    )
                return v

            nested = walk(value, fld)
            try:
                arr = np.array(nested, dtype=np.int64 if integer else np.float64)
            except (ValueError, OverflowError):
                self.fail(fld, f"expected {want} (a regular array), got {value!r}")
        if shape is not None and arr.shape != shape:
            self.fail(fld, f"expected {want}, got {value!r}")
        if not integer and not np.all(np.isfinite(arr)):
            self.fail(fld, f"must be finite, got {arr.tolist()}")
        return arr

    def array(self, v, fld: str, *, ndim=None, cols=None, rows=None, kind="iuf") -> np.ndarray:
        """A table column: an array whose dtype kind is in ``kind`` ("b" admits booleans),
        of ``ndim`` dimensions, ``cols`` columns and ``rows`` rows; floats must be finite.
        An empty list is an empty float column."""
        try:
            a = np.asarray(v)
        except (ValueError, TypeError):
            self.fail(fld, "expected a regular array of numbers")
        if a.dtype.kind not in kind or (a.size == 0 and ndim not in (None, 1) and a.ndim != ndim):
            if not (a.size == 0 and "f" in kind):
                self.fail(fld, f"expected an array of numbers, got {str(v)[:60]}")
            a = a.astype(float)
        if a.dtype.kind == "b" and "b" not in kind:
            self.fail(fld, "expected numbers, got true/false")
        if ndim is not None and a.ndim != ndim:
            self.fail(fld, f"expected a {ndim}-D array, got shape {a.shape}")
        if cols is not None and (a.ndim < 2 or a.shape[1] != cols):
            self.fail(fld, f"expected {cols} columns, got shape {a.shape}")
        if rows is not None and len(a) != rows:
            self.fail(fld, f"expected {rows} rows, got {len(a)}")
        if a.dtype.kind == "f":
            bad = first_non_finite(a, fld)
            if bad is not None:
                self.fail(bad[0], f"must be finite, got {bad[1]}")
        return a

    def flag(self, v, fld: str) -> bool:
        """``true`` or ``false`` (not 0/1)."""
        if not isinstance(v, (bool, np.bool_)):
            self.fail(fld, f"expected true or false, got {v!r}")
        return bool(v)

    def text(self, v, fld: str, want: str = "text") -> str:
        """A string."""
        if not isinstance(v, str):
            self.fail(fld, f"expected {want}, got {v!r}")
        return v
