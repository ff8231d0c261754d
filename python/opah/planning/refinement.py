"""The record of a continuous refinement of the chosen λ (see :mod:`opah.planning.refine`)."""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, fields

from ..curve.bezier import Curve


@dataclass(frozen=True)
class Refinement(Mapping):
    """What :func:`opah.planning.refine.refine` found; also a read-only mapping of its fields.

    Attributes:
        shape, op, length, clearance: the refined curve (the sample's when not improved).
        sample_shape, sample_op, sample_length: the best sample it started from.
        cbc_op, cbc_length: the polygon's classical curve (λ = 0).
        improved: the refined curve is certified clear and has a lower OP.
        iterations, message: the optimiser's.
        curve: the refined :class:`opah.Curve` (or the sample when not improved).
        mode: "lambda" (λ on the chosen polygon) or "joint" (its inner control points and
            λ together, :mod:`opah.planning.joint_refine`: the curve's control points differ).
    """

    shape: list | None = None
    op: float | None = None
    length: float | None = None
    clearance: float | None = None
    sample_shape: list | None = None
    sample_op: float | None = None
    sample_length: float | None = None
    cbc_op: float | None = None
    cbc_length: float | None = None
    improved: bool = False
    iterations: int | None = None
    message: str | None = None
    curve: Curve | None = None
    mode: str = "lambda"

    @classmethod
    def from_mapping(cls, d: Mapping) -> Refinement:
        names = {f.name for f in fields(cls)}
        return cls(**{k: v for k, v in d.items() if k in names})

    def __getitem__(self, key: str):
        if not isinstance(key, str) or key not in {f.name for f in fields(self)}:
            raise KeyError(key)
        return getattr(self, key)

    def __iter__(self) -> Iterator[str]:
        return (f.name for f in fields(self))

    def __len__(self) -> int:
        return len(fields(self))

    def to_dict(self) -> dict:
        """JSON values (the curve as control points and shape)."""
        d = {k: self[k] for k in self if k != "curve"}
        c = self.curve
        d["curve"] = (
            None
            if c is None
            else {"control_points": c.control_points.tolist(), "shape": list(c.shape)}
        )
        return d


def stop_at(deadline: float | None) -> Callable | None:
    """A ``scipy.optimize.minimize`` callback that ends the optimisation once ``deadline``
    (a ``time.perf_counter()`` value) has passed (scipy stops at a ``StopIteration`` raised
    by the callback and returns its last iterate, which the refinement certifies as any), or
    None without a deadline."""
    if deadline is None:
        return None

    def callback(*_):
        if time.perf_counter() > deadline:
            raise StopIteration

    return callback
