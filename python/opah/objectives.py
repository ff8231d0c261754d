"""The objective OP: one :class:`Objective`, a weighted sum of named terms (the paper's Eq. 7).

OP = α1 O_J + α2 O_κ + α3 O_d + α4 O_L with

* O_J = ∫ ||r'''||² du (jerk), O_κ = ∫ κ² du (curvature),
* O_d = ∫ Σ_i ||r − P_i|| du (the paper's "mean of Σ d_i": distance to the control points,
  i.e. to the original line path), O_L = L (length).

The raw terms differ by orders of magnitude and carry different units, so by default
(``normalize="chord"``) each is made dimensionless with the chord D = ||P_N − P0||: a term of
length dimension p is divided by Dᵖ (O_J / D², O_κ · D², O_d / D, O_L / D), which makes OP
invariant under rigid motions and uniform scaling. ``normalize="none"`` gives the raw form the
paper prints (without its unstated weights).

Beyond the paper, two geometric terms can be weighted in (:mod:`opah.curve.smoothness`): the
arc-length jerk J = ∫‖d³r/ds³‖² ds (p = −3) and max κ (p = −1). A scenario names them in a
``weights`` table (``weights = {length = 0.5, arc_jerk = 0.5}``); their weights are 0 unless
given, and then OP is exactly the paper's Eq. 7.

As in OMPL's ``MultiOptimizationObjective``, an :class:`Objective` is a weighted sum of
objectives: each :class:`Term` names the metric column it reads, the batch function
(:class:`MetricSource`) that computes that column, and its length dimension, from which the
objective's :attr:`~Objective.scale` follows; the chord normalisation is computed nowhere
else. A new term is one :class:`Term` in :data:`KNOWN_TERMS` (and, for a new kind of metric,
one :class:`MetricSource` in :data:`SOURCES`); an :class:`Objective` may also be built on
terms of its own (``Objective(weights, chord, terms=(...))``).

>>> obj = Objective({"jerk": 0.25, "curvature": 0.25, "distance": 0.25, "length": 0.25}, 2.0)
>>> obj.scale.tolist()[:4]
[0.25, 4.0, 0.5, 0.5]
>>> m = {"jerk_energy": 4.0, "curvature_energy": 0.5, "distance_objective": 6.0, "length": 2.0}
>>> obj.op(m)  # 0.25 * (4/4 + 0.5*4 + 6/2 + 2/2)
1.75
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import cast, overload

import numpy as np
from numpy.typing import ArrayLike

from .curve.bezier import METRICS
from .curve.smoothness import SMOOTHNESS, batch_smoothness
from .errors import OpahError
from .evaluate import batch_metrics

#: The ways of making the terms comparable: "chord" (dimensionless) or "none" (raw).
NORMALIZE_MODES = ("chord", "none")


@dataclass(frozen=True)
class MetricSource:
    """A batch function whose columns the terms read.

    Attributes:
        name: how a :class:`Term` names it ("metrics").
        columns: the columns it returns, each (S,) float64.
        compute: ``compute(control_points (4, 3), shapes (S, 3), cancel)`` → mapping of
            ``columns``, for λ anywhere (domain "any"), as a sweep evaluates them.
    """

    name: str
    columns: tuple[str, ...]
    compute: Callable[..., Mapping[str, np.ndarray]] = field(repr=False)


def _metrics(points, shapes, cancel=None):
    return batch_metrics(points, shapes, domain="any", cancel=cancel)


def _smoothness(points, shapes, cancel=None):
    return batch_smoothness(points, shapes, domain="any", cancel=cancel)


#: The sources by name. "metrics" (:func:`opah.batch_metrics`) is always evaluated; another
#: source only when one of its terms has a weight.
SOURCES: dict[str, MetricSource] = {
    s.name: s
    for s in (
        MetricSource("metrics", METRICS, _metrics),
        MetricSource("smoothness", SMOOTHNESS, _smoothness),
    )
}
PRIMARY = "metrics"


@dataclass(frozen=True)
class Term:
    """One objective term.

    Attributes:
        name: what a scenario's ``weights`` call it ("jerk").
        metric: the column it reads ("jerk_energy").
        dimension: its length dimension p (the term scales as Dᵖ under a uniform scaling);
            the chord normalisation divides it by Dᵖ.
        source: the :class:`MetricSource` that computes ``metric``.
        nonnegative: the term is ≥ 0 for every curve. The sweep's certified lower bound of
            OP (:mod:`opah.engine.bound`) counts a term outside the paper's four as 0, which
            needs it; a weighted term that is not turns pruning off.
    """

    name: str
    metric: str
    dimension: int
    source: str = PRIMARY
    nonnegative: bool = True

    def scale(self, chord: float) -> float:
        """1 / chordᵖ, the factor of the chord normalisation."""
        # 1/D, not D**-1: the bits the normalisation always had.
        return 1.0 / chord if self.dimension == 1 else chord**-self.dimension


#: The paper's four terms (Eq. 7), in the order of a scenario's list of ``weights``.
PAPER_TERMS = (
    Term("jerk", "jerk_energy", 2),
    Term("curvature", "curvature_energy", -2),
    Term("distance", "distance_objective", 1),
    Term("length", "length", 1),
)
#: The geometric terms that compare curves of any polygon or family.
GEOMETRIC_TERMS = (
    Term("arc_jerk", "arc_jerk", -3, "smoothness"),
    Term("max_curvature", "max_curvature", -1, "smoothness"),
)
#: Every term a scenario's ``weights`` may name, in the order of its record.
KNOWN_TERMS = (*PAPER_TERMS, *GEOMETRIC_TERMS)

TERMS = tuple(t.name for t in PAPER_TERMS)
#: The names of the terms beyond the paper's (a scenario's ``smoothness_weights``, in order).
SMOOTHNESS_TERMS = tuple(t.name for t in GEOMETRIC_TERMS)
WEIGHT_NAMES = tuple(t.name for t in KNOWN_TERMS)


@dataclass(frozen=True)
class Objective:
    """OP = Σ_j weights[j] · scale[j] · term_j(metrics): a weighted sum of named terms.

    Args:
        weights: a mapping term name → weight (absent terms weigh 0) or one weight per term,
            in the order of ``terms``.
        chord: D, the length scale of the "chord" normalisation.
        normalize: "chord" or "none".
        terms: the :class:`Term` s (default :data:`KNOWN_TERMS`); the terms of the "metrics"
            source are summed first, in the order of :meth:`op` (the bits OP always had),
            the others added one by one, in order, when weighted.
    """

    weights: Mapping[str, float] | Sequence[float]
    chord: float
    normalize: str = "chord"
    terms: tuple[Term, ...] = KNOWN_TERMS

    def __post_init__(self):
        names = [t.name for t in self.terms]
        w = self.weights
        if isinstance(w, Mapping):
            extra = sorted(set(w) - set(names))
            if extra:
                raise OpahError(f"weights: no term named {extra[0]!r}; terms: {names}")
            w = [w.get(n, 0.0) for n in names]
        w = tuple(float(v) for v in w)
        if len(w) != len(names):
            raise OpahError(f"weights: expected {len(names)} numbers ({names}), got {len(w)}")
        if self.normalize not in NORMALIZE_MODES:
            raise OpahError(f"normalize: expected 'chord' or 'none', got {self.normalize!r}")
        unknown = sorted({t.source for t in self.terms} - set(SOURCES))
        if unknown:
            raise OpahError(f"terms: unknown metric source {unknown[0]!r}")
        object.__setattr__(self, "weights", w)

    def folded(self, name: str, into: str) -> Objective:
        """This objective with the weight of term ``name`` moved onto term ``into`` (``name``
        then weighs 0). The ``"free"`` family ranks by ``folded("distance", into="length")``:
        O_d measures the distance to the curve's own control polygon, a reference path only
        when the polygon's points are given (the paper's obstacles), not when they are drawn.

        >>> Objective({"distance": 0.5, "length": 0.5}, 1.0).folded("distance", "length").weight("length")
        1.0
        """
        w = dict(zip(self.names, self.values, strict=True))
        if name not in w or into not in w:
            raise OpahError(f"weights: no term named {name if name not in w else into!r}")
        w[into] += w[name]
        w[name] = 0.0
        return Objective(w, self.chord, self.normalize, self.terms)

    # -- what it weighs ----------------------------------------------------------------
    @property
    def values(self) -> tuple[float, ...]:
        """The weights, one per term in the order of :attr:`terms`."""
        return cast("tuple[float, ...]", self.weights)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(t.name for t in self.terms)

    def weight(self, name: str) -> float:
        """The weight of the term ``name`` (0 for a term this objective does not have)."""
        return dict(zip(self.names, self.values, strict=True)).get(name, 0.0)

    @property
    def scale(self) -> np.ndarray:
        """(k,) the factors that make the terms comparable (ones without normalisation)."""
        if self.normalize == "chord":
            return np.array([t.scale(self.chord) for t in self.terms])
        return np.ones(len(self.terms))

    def part(self, names: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
        """((n,) weights, (n,) scale) of the terms ``names``, in that order (weight 0 and
        scale 1 for a name this objective lacks)."""
        at = {t.name: i for i, t in enumerate(self.terms)}
        w = np.asarray([*self.values, 0.0], dtype=float)
        scale = np.append(self.scale, 1.0)
        idx = [at.get(n, len(self.terms)) for n in names]
        return w[idx], scale[idx]

    def _weighted(self) -> list[int]:
        """Indices of the terms outside the primary source that have a weight."""
        return [
            i for i, t in enumerate(self.terms) if t.source != PRIMARY and self.values[i] != 0.0
        ]

    @property
    def sources(self) -> tuple[str, ...]:
        """The metric sources OP needs: the primary one, then those of weighted terms."""
        out = [PRIMARY]
        for i in self._weighted():
            if self.terms[i].source not in out:
                out.append(self.terms[i].source)
        return tuple(out)

    @property
    def columns(self) -> tuple[str, ...]:
        """The metric columns a sweep computes for OP (those of :attr:`sources`)."""
        return tuple(c for s in self.sources for c in SOURCES[s].columns)

    @property
    def bounded_by_paper_terms(self) -> bool:
        """Every weighted term outside the paper's four is ≥ 0, so a lower bound of the paper's
        part of OP bounds OP."""
        return all(
            t.nonnegative
            for t, w in zip(self.terms, self.values, strict=True)
            if w != 0.0 and t.name not in TERMS
        )

    def evaluate(self, control_points, shapes, cancel=None) -> dict[str, np.ndarray]:
        """The :attr:`columns` of the curves ``shapes`` (S, 3) on ``control_points`` (4, 3)."""
        met: dict[str, np.ndarray] = {}
        for s in self.sources:
            met.update(SOURCES[s].compute(control_points, shapes, cancel=cancel))
        return met

    def complete(self, metrics: Mapping, control_points, shapes) -> Mapping:
        """``metrics`` (a dict of (S,) arrays or of floats) with the columns OP needs and it
        lacks computed for ``shapes`` (S, 3) or (3,) on ``control_points``."""
        missing = [s for s in self.sources if SOURCES[s].columns[0] not in metrics]
        if not missing:
            return metrics
        scalar = np.ndim(next(iter(metrics.values()))) == 0
        out = dict(metrics)
        for s in missing:
            extra = SOURCES[s].compute(control_points, np.atleast_2d(shapes))
            out.update({k: (float(v[0]) if scalar else v) for k, v in extra.items()})
        return out

    # -- the value -------------------------------------------------------------------
    def term_values(self, metrics: Mapping[str, ArrayLike]) -> np.ndarray:
        """(S, k) the scaled terms ((k,) for one curve), every term's column needed."""
        raw = np.stack([np.asarray(metrics[t.metric], dtype=float) for t in self.terms], axis=-1)
        return raw * self.scale if self.normalize == "chord" else raw

    @overload
    def op(self, metrics: Mapping[str, float], control_points=None, shapes=None) -> float: ...
    @overload
    def op(
        self, metrics: Mapping[str, np.ndarray], control_points=None, shapes=None
    ) -> np.ndarray: ...
    def op(self, metrics, control_points=None, shapes=None):
        """OP per sample, (S,) (or a float for the metrics of one curve, as from ``Curve.metrics``).

        The columns of weighted terms outside ``metrics`` are computed for ``shapes`` on
        ``control_points`` when those are given (see :meth:`complete`).
        """
        if control_points is not None:
            metrics = self.complete(metrics, control_points, shapes)
        return self._op(metrics, one_curve=False)

    def op_each(self, metrics: Mapping[str, np.ndarray]) -> np.ndarray:
        """(S,) OP of S curves, each with the bits :meth:`op` gives it alone (its metrics as
        floats, summed in the one-curve order), in one vectorised pass: for tables of one
        curve per polygon (the CBC's). ``metrics``: (S,) columns, every weighted term's.

        >>> obj = Objective({"jerk": 0.25, "curvature": 0.25, "distance": 0.25, "length": 0.25}, 2.0)
        >>> m = {n: np.array([0.1, 7.0, 3.3]) for n in METRICS}
        >>> each = obj.op_each(m)
        >>> all(each[k] == obj.op({n: float(v[k]) for n, v in m.items()}) for k in range(3))
        True
        """
        return np.asarray(self._op(metrics, one_curve=True), dtype=float)

    def _op(self, metrics, one_curve: bool):
        primary = [i for i, t in enumerate(self.terms) if t.source == PRIMARY]
        raw = np.stack(
            [np.asarray(metrics[self.terms[i].metric], dtype=float) for i in primary], axis=-1
        )
        scale = self.scale
        if self.normalize == "chord":
            raw = raw * scale[primary]
        # Elementwise, in a fixed order: a matrix product's rounding depends on how many rows
        # share the call and where they sit, and a row's OP must not. The orders are those
        # the matrix product (raw·scale) @ w of earlier versions rounded in, so OP keeps its
        # bits: one curve's terms (floats, as Curve.metrics gives them) in order,
        # ((O_J + O_κ) + O_d) + O_L; a batch's rows in two lanes, the even-indexed terms and
        # the odd-indexed ones each in order, then added: (O_J + O_d) + (O_κ + O_L).
        parts = [raw[..., j] * self.values[i] for j, i in enumerate(primary)]
        if np.ndim(raw) == 1 or one_curve:
            op = np.float64(0.0) if np.ndim(raw) == 1 else np.zeros(raw.shape[:-1])
            for part in parts:
                op = op + part
        else:
            lanes = [np.zeros(raw.shape[:-1]), np.zeros(raw.shape[:-1])]
            for j, part in enumerate(parts):
                lanes[j % 2] = part if j < 2 else lanes[j % 2] + part
            op = lanes[0] + lanes[1]
        extra = None
        for i in self._weighted():
            part = np.asarray(metrics[self.terms[i].metric], dtype=float) * (
                self.values[i] * scale[i]
            )
            extra = part if extra is None else extra + part
        if extra is not None:
            op = op + extra
        return float(op) if np.ndim(op) == 0 else op

    # -- a scenario's weights -----------------------------------------------------------
    def record(self) -> list[float] | dict[str, float]:
        """The weights as a scenario writes them: the paper's list of four, or, with another
        term weighted, the table by name (every term)."""
        if not self._weighted():
            return [self.weight(n) for n in TERMS]
        return dict(zip(self.names, self.values, strict=True))


def objective_terms(
    metrics: Mapping[str, ArrayLike], chord: float, normalize: str = "chord"
) -> np.ndarray:
    """(S, 4) objective terms (O_J, O_κ, O_d, O_L) from :func:`opah.batch_metrics` output."""
    return Objective((0.25,) * 4, chord, normalize, PAPER_TERMS).term_values(metrics)


@overload
def op_value(
    metrics: Mapping[str, float],
    weights: ArrayLike,
    chord: float,
    normalize: str = "chord",
    smoothness_weights: ArrayLike | None = None,
) -> float: ...
@overload
def op_value(
    metrics: Mapping[str, np.ndarray],
    weights: ArrayLike,
    chord: float,
    normalize: str = "chord",
    smoothness_weights: ArrayLike | None = None,
) -> np.ndarray: ...
def op_value(
    metrics: Mapping[str, float] | Mapping[str, np.ndarray],
    weights: ArrayLike,
    chord: float,
    normalize: str = "chord",
    smoothness_weights: ArrayLike | None = None,
) -> float | np.ndarray:
    """OP per sample, (S,) (or a float for the metrics of one curve); see :meth:`Objective.op`.

    ``weights``: the paper's four; ``smoothness_weights``: (w_arc_jerk, w_max_curvature),
    and when either is nonzero the metrics need ``arc_jerk`` and ``max_curvature`` too."""
    w = tuple(np.asarray(weights, dtype=float).tolist())
    s = (0.0,) * len(SMOOTHNESS_TERMS) if smoothness_weights is None else smoothness_weights
    smooth = tuple(np.asarray(s, dtype=float).tolist())
    return Objective(dict(zip(WEIGHT_NAMES, w + smooth, strict=True)), chord, normalize).op(metrics)


def parse_weights(w, smooth, number, fail):
    """(the paper's four weights, the weights of :data:`SMOOTHNESS_TERMS`) from a scenario's
    ``weights``: a list of four (the paper's terms, ``smooth`` kept) or a table by
    :data:`WEIGHT_NAMES` (missing names 0); all ≥ 0 and summing to 1. ``number(value,
    field)`` reads one number, ``fail(field, message)`` raises naming the field."""
    if isinstance(w, Mapping):
        unknown = sorted(set(w) - set(WEIGHT_NAMES))
        if unknown:
            fail(f"weights.{unknown[0]}", f"unknown term; expected {', '.join(WEIGHT_NAMES)}")
        named = {k: number(w.get(k, 0.0), f"weights.{k}") for k in WEIGHT_NAMES}
        w = [named[k] for k in TERMS]
        smooth = tuple(named[k] for k in SMOOTHNESS_TERMS)
    if isinstance(w, (str, bytes)) or not isinstance(w, (Sequence, np.ndarray)) or len(w) != 4:
        fail(
            "weights",
            f"expected 4 numbers (jerk, curvature, distance, length) or a table by name "
            f"({', '.join(WEIGHT_NAMES)}), got {w!r}",
        )
    ws = tuple(number(v, f"weights[{i}]") for i, v in enumerate(w))
    n = len(SMOOTHNESS_TERMS)
    if not isinstance(smooth, (Sequence, np.ndarray)) or len(smooth) != n:
        fail("smoothness_weights", f"expected {n} numbers, got {smooth!r}")
    smooth = tuple(number(v, f"weights.{k}") for k, v in zip(SMOOTHNESS_TERMS, smooth, strict=True))
    every = ws + smooth
    if not all(math.isfinite(v) for v in every):  # pragma: no cover - number() checks
        fail("weights", f"must be finite, got {list(every)}")
    if any(v < 0 for v in every):
        fail("weights", f"every weight must be ≥ 0, got {list(every)}")
    if abs(sum(every) - 1.0) > 1e-9:
        fail("weights", f"must sum to 1, got {list(every)} (sum {sum(every):.12g})")
    return ws, smooth


__all__ = [
    "GEOMETRIC_TERMS",
    "KNOWN_TERMS",
    "NORMALIZE_MODES",
    "PAPER_TERMS",
    "SOURCES",
    "TERMS",
    "WEIGHT_NAMES",
    "MetricSource",
    "Objective",
    "Term",
    "objective_terms",
    "op_value",
]
