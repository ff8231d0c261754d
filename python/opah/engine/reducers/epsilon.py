"""A bounded Pareto front: an ε-dominance archive of the valid curves on (O_J, O_κ, O_d, O_L).

Objective space is cut into boxes of widths ε (one per objective, fixed before the sweep):
curve f lies in box ⌊(f − lo) / ε⌋. The archive of a set S of curves keeps

* the boxes no other box of S dominates (box a dominates box b when a ≤ b in every index
  and a ≠ b), and
* in each such box one curve: the least under the total order (Σ (f − lo)/ε, f
  lexicographically, polygon, sample, side). The sum is monotone in every objective, so that
  curve is not dominated by any other curve of its box.

Hence (proved in ``tests/engine/test_epsilon_front.py``'s docstring and checked there against the
brute-force front): every curve p of S has an archive curve a with a < p + ε in every
objective (ε-dominance), and no archive curve is dominated by any curve of S. It is a subset
of the exact front, at most one curve per box. Both rules pick minima under orders fixed
before the data, so the archive of a union is the archive of the parts' archives: merges are
exact, associative and commutative, like the other reducers'.

ε: by default 10⁻³ of each objective's range, the range (max − min) taken over a pilot of the
sweep's own draws fixed by the stream: the first :data:`PILOT_PAIRS` pairs of block 0 of up to
:data:`PILOT_POLYGONS` polygons, evenly spaced, both curves of each pair, valid or not (for
the free family, each pair on its own drawn polygon). A user
may give other relative values (``relative=``, one or four) or the widths themselves
(``widths=``, four values in the objectives' units).

Size: at most one curve per box on the non-dominated layer of the box grid, whatever the
number of samples; at the default ε that is at most the ~10⁹ boxes a 3-D front surface crosses
in a grid of 10³ boxes per axis. In practice the heavy tails of O_J and O_κ make their boxes
wide: on the paper's Example 1 (seed 3) the archive held 292 curves where the exact front held
1,391 (4×10⁴ curves), and 597 against 10,885 (4×10⁵ curves). A coarser ε (e.g.
``relative=1e-2``) bounds it further.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ... import _core
from ...errors import OpahError
from ..free_stream import FreeStream
from .base import Reducer
from .front import OBJECTIVES, Front

#: The default ε, relative to each objective's pilot range.
RELATIVE = 1e-3
PILOT_POLYGONS = 16
PILOT_PAIRS = 256


def pilot_objectives(spec) -> np.ndarray:
    """(n, 4) the objectives of the pilot curves (see the module's docstring)."""
    m = spec.n_polygons
    picks = np.unique(np.linspace(0, m - 1, min(m, PILOT_POLYGONS)).round().astype(np.int64))
    rows = []
    for k in picks:
        shapes = spec.stream.pair_shapes(int(k), 0)[:, :PILOT_PAIRS].reshape(-1, 3)
        # The spec's polygons and its stream's λ are checked: they go to the core as they are.
        shapes = np.ascontiguousarray(shapes)
        met: Mapping[str, np.ndarray]
        if isinstance(spec.stream, FreeStream):
            # Each free sample has a polygon of its own (the spec's one polygon is the chord,
            # a stand-in): the pilot's curves are on theirs, λ rows then λ* rows.
            own = spec.stream.draw(0)[1][:PILOT_PAIRS]
            met = _core.batch_metrics_per_polygon(np.concatenate([own, own]), shapes, "any")
        else:
            met = _core.batch_metrics(spec.polygons[k], shapes, "any")
        rows.append(np.stack([met[n] for n in OBJECTIVES], axis=1))
    obj = np.concatenate(rows)
    return obj[np.isfinite(obj).all(axis=1)]


class EpsilonFront(Reducer):
    """The ε-dominance archive (see the module's docstring); result: a :class:`Front`.

    Args:
        relative: ε as a fraction of each objective's pilot range (one value or four).
        widths: ε itself, four positive values (then ``relative`` is not used).

    ``lo`` (the boxes' origin, the pilot's minimum) and ``widths`` are fixed by
    :meth:`prepare` on the client before any block runs and travel with the reducer.
    """

    name = "pareto"
    needs_every_valid_curve = True

    def __init__(self, relative=RELATIVE, widths=None, lo=None, hint_size: int = 256):
        self.relative = _positive4(relative, "epsilon", broadcast=True)
        self.widths = None if widths is None else _positive4(widths, "widths")
        self.lo = None if lo is None else np.asarray(lo, dtype=np.float64)
        self.hint_size = int(hint_size)

    def __repr__(self) -> str:
        if self.widths is not None:
            return f"EpsilonFront(widths={self.widths.tolist()})"
        return f"EpsilonFront(relative={self.relative.tolist()})"

    def prepare(self, spec) -> EpsilonFront:
        """This reducer with its box origin and widths fixed for ``spec``."""
        if self.lo is not None and self.widths is not None:
            return self
        obj = pilot_objectives(spec)
        lo = obj.min(axis=0) if len(obj) else np.zeros(4)
        widths = self.widths
        if widths is None:
            span = obj.max(axis=0) - lo if len(obj) else np.zeros(4)
            # A flat pilot (one curve shape) has no range: fall back to the magnitude.
            span = np.where(span > 0, span, np.maximum(np.abs(lo), 1.0))
            widths = self.relative * span
        return EpsilonFront(
            self.relative, widths, lo if self.lo is None else self.lo, self.hint_size
        )

    # -- the archive -------------------------------------------------------------------------
    def boxes(self, obj: np.ndarray) -> np.ndarray:
        """(n, 4) float64 box indices (integers) of objectives ``obj`` (n, 4)."""
        self._check_prepared()
        return np.floor((obj - self.lo) / self.widths)

    def archive(self, f: Front, hint: np.ndarray | None = None) -> Front:
        """The archive of the curves of ``f``, sorted by (polygon, sample, side); curves in a
        box that a box of ``hint`` (boxes holding valid curves) dominates are left out.
        Computed by the core (``opah._core.epsilon_archive``)."""
        if len(f) == 0:
            return f
        return f.take(self._keep(f.objectives, f.polygon, f.sample, f.side, hint))

    def _keep(self, objectives, polygon, sample, side, hint) -> np.ndarray:
        """(k,) the rows :meth:`archive` keeps of curves given as arrays."""
        self._check_prepared()
        assert self.lo is not None and self.widths is not None
        return _core.epsilon_archive(
            np.ascontiguousarray(objectives, dtype=np.float64),
            np.ascontiguousarray(polygon, dtype=np.int64),
            np.ascontiguousarray(sample, dtype=np.int64),
            np.ascontiguousarray(side, dtype=np.int64),
            tuple(self.lo.tolist()),
            tuple(self.widths.tolist()),
            np.ascontiguousarray(np.zeros((0, 4)) if hint is None else hint, dtype=np.float64),
        )

    def result(self, spec, partial: Front) -> Front:
        """The archive, with the box widths it was built with (``Front.widths``)."""
        return Front(
            partial.polygon,
            partial.sample,
            partial.side,
            partial.objectives,
            partial.shape,
            widths=self.widths,
        )

    def _check_prepared(self) -> None:
        if self.lo is None or self.widths is None:
            raise RuntimeError("EpsilonFront.prepare(spec) must run before the blocks")

    # -- Reducer -----------------------------------------------------------------------------
    def empty(self, spec) -> Front:
        return Front()

    def hint(self, partial: Front, previous=None) -> np.ndarray:
        """Up to ``hint_size`` archive boxes: a curve in a box one of them dominates is in no
        archive of the sweep (its box is dominated by a box that holds a valid curve)."""
        b = self.boxes(partial.objectives) if len(partial) else np.zeros((0, 4))
        if previous is not None and len(previous):
            b = np.concatenate([previous, b])
        return _least_sums(b, self.hint_size)

    def tighter(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        if a is b:
            return a
        return _least_sums(np.concatenate([a, b]), self.hint_size)

    def block(self, data) -> Front:
        # The core keeps few of the block's curves: only those are gathered into a Front.
        cols = [data.columns.index(n) for n in OBJECTIVES]
        if self.name in data.core:  # the rows the block's one core call kept (side · n + row)
            kept = data.core[self.name]
            s, r = np.divmod(kept, data.n)
            obj = data._metrics[s, r][:, cols]
            return Front(data.row_polygon[r], data.samples[r], s, obj, data.shapes[s, r])
        rows, obj, side = [], [], []
        for s in (0, 1):
            r, values, _ = data.valid_metrics(s)
            o = values[:, cols]
            ok = np.isfinite(o).all(axis=1)
            if not ok.all():
                r, o = r[ok], o[ok]
            rows.append(r)
            obj.append(o)
            side.append(np.full(len(r), s, np.int64))
        rows_, obj_, side_ = (np.concatenate(x) for x in (rows, obj, side))
        if len(rows_) == 0:
            return Front()
        keep = self._keep(
            obj_, data.row_polygon[rows_], data.samples[rows_], side_, data.hints.get(self.name)
        )
        r, s = rows_[keep], side_[keep]
        return Front(data.row_polygon[r], data.samples[r], s, obj_[keep], data.shapes[s, r])

    def merge(self, a: Front, b: Front) -> Front:
        if len(a) == 0:
            return b
        if len(b) == 0:
            return a
        return self.archive(Front.concat(a, b))


def _least_sums(boxes: np.ndarray, n: int) -> np.ndarray:
    """Up to ``n`` of ``boxes`` with the least sums of their indices (those that dominate most
    of the space; any subset is a valid hint, so ties may fall either way)."""
    if len(boxes) <= n:
        return boxes
    return boxes[np.argpartition(boxes.sum(axis=1), n - 1)[:n]]


def _positive4(v, name: str, broadcast: bool = False) -> np.ndarray:
    """Four finite numbers > 0 (one per objective; one for all when ``broadcast``)."""
    want = "one or four numbers > 0" if broadcast else "four numbers > 0 (one per objective)"
    try:
        a = np.asarray(v)
        if a.dtype.kind not in "iuf" or a.dtype == bool:
            raise TypeError
        a = a.astype(np.float64)
        if broadcast and a.ndim == 0:
            a = np.full(4, float(a))
    except (TypeError, ValueError):
        raise OpahError(f"{name}: expected {want}, got {v!r}") from None
    if a.shape != (4,) or not (np.isfinite(a).all() and (a > 0).all()):
        raise OpahError(f"{name}: expected {want}, got {v!r}")
    return a
