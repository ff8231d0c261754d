"""Argument checking shared by the public functions: every error names its argument."""

from __future__ import annotations

import numpy as np

from .errors import ArrayShapeError, NonFiniteError, OpahError

# The core's largest coordinate, radius or distance (rust/core/src/error.rs MAX_COORDINATE);
# tests/test_strict_input.py pins the two equal.
MAX_COORDINATE = 1e50


def magnitude_message(value: float) -> str:
    """The core's words for a coordinate, radius or margin beyond :data:`MAX_COORDINATE`."""

    def show(v: float) -> str:  # as the core prints it: 1e100, 2.5e60
        return repr(float(v)).replace("e+", "e")

    return (
        f"= {show(value)} exceeds {show(MAX_COORDINATE)} in magnitude: distances would "
        "overflow float64 (rescale the scene's units)"
    )


def as_array(value, name: str, *, ndim: int | None = None) -> np.ndarray:
    """``value`` as a C-contiguous, aligned float64 array, or an OpahError naming ``name``.

    Anything numpy can view as float64 is accepted (lists, other float and integer dtypes,
    strided or unaligned arrays: copied). Booleans are not numbers and complex numbers are
    not real: both are rejected.
    """
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError, OverflowError) as exc:
        raise OpahError(f"{name}: cannot be read as an array of numbers ({exc})") from None
    if raw.dtype.kind == "b":
        raise OpahError(f"{name}: expected numbers, got booleans")
    if raw.dtype.kind == "c":  # float64 would drop the imaginary part silently
        raise OpahError(f"{name}: expected real numbers, got complex values")
    try:
        arr = np.asarray(raw, dtype=np.float64)
        if arr.ndim:
            # The core reads C-contiguous, aligned float64: copy anything else (a strided
            # view, or an unaligned buffer such as dask or a bytes-backed frombuffer gives).
            arr = np.require(arr, np.float64, ["C", "A"])
    except (TypeError, ValueError, OverflowError) as exc:
        raise OpahError(f"{name}: cannot be read as an array of numbers ({exc})") from None
    if ndim is not None and arr.ndim != ndim:
        raise ArrayShapeError(f"{name}: expected a {ndim}-D array, got shape {arr.shape}")
    return arr


def finite(arr: np.ndarray, name: str) -> np.ndarray:
    """``arr`` unchanged, or NonFiniteError naming the first bad entry."""
    bad = ~np.isfinite(arr)
    if bad.any():
        idx = tuple(int(i) for i in np.argwhere(bad)[0])
        where = ", ".join(map(str, idx))
        raise NonFiniteError(f"{name}: {name}[{where}] = {arr[idx]} is not finite")
    return arr


def points(value, name: str, *, dims=(3,), count: int | None = None) -> np.ndarray:
    """An (n, d) float64 array of finite points, d in ``dims``."""
    arr = as_array(value, name)
    if arr.ndim == 1 and count is None and arr.shape[0] in dims:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] not in dims or (count is not None and arr.shape[0] != count):
        rows = "n" if count is None else str(count)
        want = " or ".join(f"({rows}, {d})" for d in dims)
        raise ArrayShapeError(f"{name}: expected an array of shape {want}, got {arr.shape}")
    return finite(arr, name)


def point(value, name: str, dim: int = 3) -> np.ndarray:
    """One finite point of dimension ``dim``, shape (dim,)."""
    arr = as_array(value, name)
    if arr.shape != (dim,):
        raise ArrayShapeError(f"{name}: expected a point of shape ({dim},), got {arr.shape}")
    return finite(arr, name)


def positive(value, name: str, *, allow_zero: bool = False, distance: bool = False) -> float:
    """A finite float > 0 (or ≥ 0 with ``allow_zero``); a ``distance`` (a margin, a radius)
    is also at most :data:`MAX_COORDINATE`. Complex numbers and booleans are refused."""
    if isinstance(value, (complex, np.complexfloating, bool, np.bool_)):
        raise OpahError(f"{name}: expected a real number, got {value!r}")
    try:
        x = float(value)
    except (TypeError, ValueError, OverflowError):
        raise OpahError(f"{name}: expected a number, got {value!r}") from None
    if not np.isfinite(x):
        raise NonFiniteError(f"{name}: {x} is not finite")
    if x < 0 or (x == 0 and not allow_zero):
        raise OpahError(f"{name}: must be {'≥' if allow_zero else '>'} 0, got {x}")
    if distance and x > MAX_COORDINATE:
        raise OpahError(f"{name} {magnitude_message(x)}")
    return x


def first_non_finite(obj, where: str = "") -> tuple[str, float] | None:
    """The path (``pair.op``, ``candidates.op[3]``) and value of the first NaN or ±inf in a
    nest of dicts, lists and arrays, or None when every number is finite."""
    if isinstance(obj, dict):
        for k, v in obj.items():
            found = first_non_finite(v, f"{where}.{k}" if where else str(k))
            if found is not None:
                return found
        return None
    if isinstance(obj, np.ndarray):
        if obj.dtype.kind not in "fc":
            return None
        bad = np.argwhere(~np.isfinite(obj))
        if not len(bad):
            return None
        idx = tuple(int(i) for i in bad[0])
        return f"{where}[{', '.join(map(str, idx))}]", float(obj[idx])
    if isinstance(obj, (list, tuple)):
        for i, v in enumerate(obj):
            found = first_non_finite(v, f"{where}[{i}]")
            if found is not None:
                return found
        return None
    if isinstance(obj, (float, np.floating)) and not np.isfinite(obj):
        return where, float(obj)
    return None


def cancel_token(value, name: str = "cancel"):
    """None or an :class:`opah.CancelToken`, as the core's batch calls take it."""
    from ._core import CancelToken

    if value is None or isinstance(value, CancelToken):
        return value
    raise OpahError(f"{name}: expected None or an opah.CancelToken, got {type(value).__name__}")
