"""The multi-objective function of the paper's Eq. 7, from batch metrics.

OP = α1 O_J + α2 O_κ + α3 O_d + α4 O_L with

* O_J = ∫ ||r'''||² du (jerk), O_κ = ∫ κ² du (curvature),
* O_d = ∫ Σ_i ||r − P_i|| du (the paper's "mean of Σ d_i": distance to the control points,
  i.e. to the original line path), O_L = L (length).

The raw terms differ by orders of magnitude and carry different units, so by default
(``normalize="chord"``) each is made dimensionless with the chord D = ||P_N − P0||:
O_J / D², O_κ · D², O_d / D, O_L / D — invariant under rigid motions and uniform scaling.
``normalize="none"`` gives the raw form the paper prints (without its unstated weights).

Beyond the paper, two geometric terms can be weighted in (:mod:`opah.curve.smoothness`): the
arc-length jerk J = ∫‖d³r/ds³‖² ds and max κ, normalised as J·D³ and max κ·D. A scenario
names them in a ``weights`` table (``weights = {length = 0.5, arc_jerk = 0.5}``); their
weights are 0 unless given, and then OP is exactly the paper's Eq. 7.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import overload

import numpy as np
from numpy.typing import ArrayLike

from .errors import OpahError

TERMS = ("jerk", "curvature", "distance", "length")
#: The geometric terms a ``weights`` table may add, and the metric each one weighs.
SMOOTHNESS_TERMS = ("arc_jerk", "max_curvature")
WEIGHT_NAMES = (*TERMS, *SMOOTHNESS_TERMS)


def smoothness_part(
    metrics: Mapping[str, ArrayLike], weights: ArrayLike, chord: float, normalize: str = "chord"
) -> np.ndarray:
    """(S,) w5·J + w6·max κ (×D³ and ×D under ``normalize="chord"``) from the
    ``arc_jerk`` and ``max_curvature`` columns of :func:`opah.curve.batch_smoothness`."""
    w = np.asarray(weights, dtype=float)
    scale = np.array([chord**3, chord]) if normalize == "chord" else np.ones(2)
    j = np.asarray(metrics["arc_jerk"], dtype=float)
    k = np.asarray(metrics["max_curvature"], dtype=float)
    return j * (w[0] * scale[0]) + k * (w[1] * scale[1])


def objective_terms(
    metrics: Mapping[str, ArrayLike], chord: float, normalize: str = "chord"
) -> np.ndarray:
    """(S, 4) objective terms (O_J, O_κ, O_d, O_L) from :func:`opah.batch_metrics` output."""
    terms = np.stack(
        [
            np.asarray(metrics["jerk_energy"], dtype=float),
            np.asarray(metrics["curvature_energy"], dtype=float),
            np.asarray(metrics["distance_objective"], dtype=float),
            np.asarray(metrics["length"], dtype=float),
        ],
        axis=-1,
    )
    if normalize == "chord":
        terms = terms * np.array([chord**-2, chord**2, 1.0 / chord, 1.0 / chord])
    elif normalize != "none":
        raise OpahError(f"normalize: expected 'chord' or 'none', got {normalize!r}")
    return terms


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
    """OP per sample, (S,) (or a float for the metrics of one curve, as from ``Curve.metrics``).

    ``smoothness_weights``: (w_arc_jerk, w_max_curvature); when either is nonzero the
    metrics need ``arc_jerk`` and ``max_curvature`` too (see :func:`smoothness_part`)."""
    op = objective_terms(metrics, chord, normalize) @ np.asarray(weights, dtype=float)
    if smoothness_weights is not None and np.any(np.asarray(smoothness_weights, dtype=float)):
        op = op + smoothness_part(metrics, smoothness_weights, chord, normalize)
    return float(op) if np.ndim(op) == 0 else op


def scenario_op(sc, metrics: Mapping, control_points=None, shapes=None):
    """OP under the scenario ``sc``'s weights (its smoothness terms included) of ``metrics``
    (a dict of (S,) arrays or of floats); when the scenario weighs the smoothness terms and
    ``metrics`` lacks them, they are computed for ``shapes`` (S, 3) on ``control_points``."""
    if any(sc.smoothness_weights) and "arc_jerk" not in metrics:
        from .curve.smoothness import batch_smoothness  # the core binding; only these terms need it

        extra = batch_smoothness(control_points, np.atleast_2d(shapes), domain="any")
        scalar = np.ndim(next(iter(metrics.values()))) == 0
        metrics = {**metrics, **{k: (float(v[0]) if scalar else v) for k, v in extra.items()}}
    return op_value(metrics, sc.weights, sc.chord, sc.normalize, sc.smoothness_weights)


def parse_weights(w, smooth, number, fail):
    """(the paper's four weights, the two smoothness weights) from a scenario's ``weights``:
    a list of four (the paper's terms, ``smooth`` kept) or a table by :data:`WEIGHT_NAMES`
    (missing names 0); all six ≥ 0 and summing to 1. ``number(value, field)`` reads one
    number, ``fail(field, message)`` raises naming the field."""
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
    if not isinstance(smooth, (Sequence, np.ndarray)) or len(smooth) != 2:
        fail("smoothness_weights", f"expected 2 numbers, got {smooth!r}")
    smooth = tuple(number(v, f"weights.{k}") for k, v in zip(SMOOTHNESS_TERMS, smooth, strict=True))
    every = ws + smooth
    if not all(math.isfinite(v) for v in every):  # pragma: no cover - number() checks
        fail("weights", f"must be finite, got {list(every)}")
    if any(v < 0 for v in every):
        fail("weights", f"every weight must be ≥ 0, got {list(every)}")
    if abs(sum(every) - 1.0) > 1e-9:
        fail("weights", f"must sum to 1, got {list(every)} (sum {sum(every):.12g})")
    return ws, smooth


def weights_record(weights, smooth):
    """A scenario's ``weights`` as written: the paper's list of four, or, with a smoothness
    term, the table by name."""
    if not any(smooth):
        return list(weights)
    return dict(zip(WEIGHT_NAMES, (*weights, *smooth), strict=True))
