"""Type stubs of the Rust extension module. Arrays are C-contiguous float64.

Checked against the built module by ``python -m mypy.stubtest opah._core`` (``make lint`` and
tests/test_typing.py). The classes are PyO3 classes: final (not subclassable), with their
constructor in ``__new__``.
"""

from collections.abc import Callable
from typing import Any, TypeAlias, TypeVar, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "METRIC_NAMES",
    "SMOOTHNESS_NAMES",
    "ArmCore",
    "ArrayShapeError",
    "CancelToken",
    "Cancelled",
    "ChainCore",
    "CurveCore",
    "DegenerateError",
    "DomainError",
    "NonFiniteError",
    "OpahError",
    "SceneCore",
    "ThreadPool",
    "__version__",
    "basis",
    "batch_clearance",
    "batch_clearance_per_polygon",
    "batch_evaluate_runs",
    "batch_jerk_energy",
    "batch_jerk_energy_per_polygon",
    "batch_jerk_energy_runs",
    "batch_metrics",
    "batch_metrics_per_polygon",
    "batch_metrics_work",
    "batch_nearest",
    "batch_smoothness",
    "batch_smoothness_per_polygon",
    "cells_lookup",
    "clearance",
    "dense_block",
    "dense_chunk",
    "epsilon_archive",
    "global_threads",
    "point_bound",
    "segment_stats",
    "stream_shapes",
    "stream_shapes_batch",
    "stream_unit",
    "unit_shapes",
]

__version__: str
#: The columns of batch_metrics, in order.
METRIC_NAMES: tuple[str, ...]
#: The columns of batch_smoothness, in order.
SMOOTHNESS_NAMES: tuple[str, ...]

class OpahError(ValueError):
    arg: str | None
    loc: tuple[str | int, ...]

class NonFiniteError(OpahError): ...
class ArrayShapeError(OpahError): ...
class DomainError(OpahError): ...
class DegenerateError(OpahError): ...
class Cancelled(Exception): ...

@final
class CancelToken:
    """A cancellation flag shared with running batch calls (pass as ``cancel=``)."""

    def __new__(cls) -> CancelToken: ...
    def cancel(self) -> None: ...
    @property
    def is_cancelled(self) -> bool: ...

_F64: TypeAlias = npt.NDArray[np.float64]
_T = TypeVar("_T")

def basis(t: _F64, shape: _F64) -> _F64: ...
def batch_metrics(
    control_points: _F64,
    shapes: _F64,
    domain: str,
    scene: SceneCore | None = None,
    tool_radius: float = 0.0,
    margin: float | None = None,
    tolerance: float | None = None,
    cancel: CancelToken | None = None,
    accuracy: str = "default",
) -> dict[str, _F64]: ...
def batch_evaluate_runs(
    control_points: _F64,
    index: npt.NDArray[np.int64],
    shapes: _F64,
    domain: str,
    scene: SceneCore | None = None,
    tool_radius: float = 0.0,
    margin: float | None = None,
    tolerance: float | None = None,
    metrics: bool = True,
    cancel: CancelToken | None = None,
) -> dict[str, _F64]: ...
def batch_jerk_energy_runs(
    control_points: _F64, index: npt.NDArray[np.int64], shapes: _F64, domain: str
) -> _F64: ...
def batch_jerk_energy(control_points: _F64, shapes: _F64, domain: str) -> _F64: ...
def batch_metrics_work(
    control_points: _F64, shapes: _F64, domain: str, accuracy: str = "default"
) -> dict[str, float]: ...
def batch_smoothness(
    control_points: _F64, shapes: _F64, domain: str, cancel: CancelToken | None = None
) -> dict[str, _F64]: ...
def batch_metrics_per_polygon(
    control_points: _F64,
    shapes: _F64,
    domain: str,
    cancel: CancelToken | None = None,
    accuracy: str = "default",
) -> dict[str, _F64]: ...
def batch_jerk_energy_per_polygon(control_points: _F64, shapes: _F64, domain: str) -> _F64: ...
def batch_smoothness_per_polygon(
    control_points: _F64, shapes: _F64, domain: str, cancel: CancelToken | None = None
) -> dict[str, _F64]: ...
def batch_clearance_per_polygon(
    control_points: _F64,
    shapes: _F64,
    scene: SceneCore,
    domain: str,
    tool_radius: float = 0.0,
    margin: float | None = None,
    tolerance: float | None = None,
    cancel: CancelToken | None = None,
) -> _F64: ...

@final
class SceneCore:
    """Obstacles (dict specs from opah.scene) with parry's bounding-volume hierarchy."""

    def __new__(cls, specs: list[dict[str, Any]]) -> SceneCore: ...
    def __len__(self) -> int: ...
    def leaf_count(self) -> int: ...

def clearance(
    control_points: _F64,
    shape: _F64,
    scene: SceneCore,
    domain: str,
    tolerance: float | None = None,
    tool_radius: float = 0.0,
) -> tuple[float, float, float, tuple[float, float, float], int | None, float]: ...
def point_bound(point: _F64, scene: SceneCore) -> float: ...
def batch_nearest(
    control_points: _F64,
    shapes: _F64,
    scene: SceneCore,
    domain: str,
    tolerance: float | None = None,
    cancel: CancelToken | None = None,
) -> tuple[_F64, npt.NDArray[np.int64]]: ...
def batch_clearance(
    control_points: _F64,
    shapes: _F64,
    scene: SceneCore,
    domain: str,
    tool_radius: float = 0.0,
    margin: float | None = None,
    tolerance: float | None = None,
    cancel: CancelToken | None = None,
) -> _F64: ...
def stream_unit(entropy: list[int], spawn_key: list[int], pool_size: int, n: int) -> _F64: ...
def cells_lookup(
    shapes: _F64,
    low: tuple[float, float, float],
    high: tuple[float, float, float],
    verdict: npt.NDArray[np.int8],
    outside: int,
) -> npt.NDArray[np.int8]: ...
def stream_shapes(
    entropy: list[int],
    spawn_key: list[int],
    pool_size: int,
    n: int,
    low: tuple[float, float, float],
    high: tuple[float, float, float],
) -> _F64: ...
def segment_stats(values: _F64, offsets: npt.NDArray[np.int64]) -> dict[str, npt.NDArray[Any]]: ...
def epsilon_archive(
    objectives: _F64,
    polygon: npt.NDArray[np.int64],
    sample: npt.NDArray[np.int64],
    side: npt.NDArray[np.int64],
    lo: tuple[float, float, float, float],
    widths: tuple[float, float, float, float],
    hint: _F64,
) -> npt.NDArray[np.int64]: ...
def dense_block(
    control_points: _F64,
    shapes: _F64,
    scene: SceneCore,
    tool_radius: float,
    margin: float,
    op_terms: list[tuple[int, float | None, float]],
    summary: bool,
    cells: tuple[
        tuple[float, float, float],
        tuple[float, float, float],
        npt.NDArray[np.int8],
        float,
        float,
    ]
    | None = None,
    archive: tuple[
        int,
        npt.NDArray[np.int64],
        tuple[float, float, float, float],
        tuple[float, float, float, float],
        _F64,
    ]
    | None = None,
    cancel: CancelToken | None = None,
) -> dict[str, npt.NDArray[Any]]: ...
def dense_chunk(
    control_points: _F64,
    polygon: int,
    blocks: list[tuple[_F64, npt.NDArray[np.int64]]],
    scene: SceneCore,
    tool_radius: float,
    margin: float,
    op_terms: list[tuple[int, float | None, float]],
    summary: bool,
    best: int,
    cells: tuple[
        tuple[float, float, float],
        tuple[float, float, float],
        npt.NDArray[np.int8],
        float,
        float,
    ]
    | None = None,
    archive: tuple[
        tuple[float, float, float, float],
        tuple[float, float, float, float],
        _F64,
    ]
    | None = None,
    cancel: CancelToken | None = None,
) -> dict[str, Any]: ...
def stream_shapes_batch(
    entropy: list[int],
    spawn_prefix: list[int],
    pool_size: int,
    keys: list[tuple[int, int, int]],
    low: tuple[float, float, float],
    high: tuple[float, float, float],
) -> _F64: ...
def unit_shapes(
    u: _F64, low: tuple[float, float, float], high: tuple[float, float, float]
) -> _F64: ...

@final
class ChainCore:
    """A serial chain (joint kinds, origins xyz/rpy, axes, limits) for FK, Jacobians and IK."""

    def __new__(
        cls, kinds: list[str], xyz: _F64, rpy: _F64, axis: _F64, lower: _F64, upper: _F64
    ) -> ChainCore: ...
    dof: int
    reach: tuple[_F64, float]
    def fk(self, q: _F64) -> _F64: ...
    def jacobian(self, q: _F64) -> _F64: ...
    def jacobians(self, q: _F64) -> _F64: ...
    def ik(
        self,
        points: _F64,
        q0: _F64,
        mode: str,
        rotations: _F64 | None,
        tol: float,
        rot_tol: float,
        max_iter: int,
        max_jump: float,
        max_subdivision: int,
        damping: float,
        max_step: float,
    ) -> tuple[_F64, _F64, _F64, npt.NDArray[np.uint32], int | None, str]: ...

@final
class ArmCore:
    """A chain and the collision capsules of its links (frame, a, b, radius), for clearance."""

    def __new__(
        cls, chain: ChainCore, frames: list[int], a: _F64, b: _F64, radius: _F64
    ) -> ArmCore: ...
    def lever(self) -> _F64: ...
    def segments(self, q: _F64) -> _F64: ...
    def clearance(
        self,
        t: _F64,
        q: _F64,
        qdd_bound: _F64 | None,
        scene: SceneCore,
        rotation: _F64,
        offset: _F64,
        scale: float,
        mode: str,
        value: float,
        max_evaluations: int | None = None,
    ) -> list[dict[str, Any]]: ...

@final
class CurveCore:
    """One curve: its power form, points, derivatives, metrics and arc length."""

    def __new__(cls, control_points: _F64, shape: _F64, domain: str) -> CurveCore: ...
    def dim(self) -> int: ...
    def evaluate(self, t: _F64) -> _F64: ...
    def derivative(self, t: _F64, order: int) -> _F64: ...
    def curvature(self, t: _F64) -> _F64: ...
    def torsion(self, t: _F64) -> _F64: ...
    def arc_length(self, t: _F64) -> _F64: ...
    def parameter_at_length(self, s: _F64) -> _F64: ...
    def length(self) -> float: ...
    def arc_length_points(self, n_points: int) -> tuple[_F64, _F64]: ...
    def jerk_energy(self) -> float: ...
    def metrics(self) -> dict[str, float]: ...
    def power_coefficients(self) -> _F64: ...
    def affine_parts(self) -> tuple[_F64, npt.NDArray[np.float64]]: ...
    def jerk_matrix(self) -> _F64: ...

def global_threads() -> int: ...

@final
class ThreadPool:
    """A rayon pool of a chosen size; ``install(f)`` runs ``f()`` on it (GIL released)."""

    def __new__(cls, threads: int) -> ThreadPool: ...
    @property
    def threads(self) -> int: ...
    def install(self, f: Callable[[], _T]) -> _T: ...
