"""The multi-objective function of the paper's Eq. 7, from batch metrics.

OP = α1 O_J + α2 O_κ + α3 O_d + α4 O_L with

* O_J = ∫ ||r'''||² du (jerk), O_κ = ∫ κ² du (curvature),
* O_d = ∫ Σ_i ||r − P_i|| du (the paper's "mean of Σ d_i": distance to the control points,
  i.e. to the original line path), O_L = L (length).

The raw terms differ by orders of magnitude and carry different units, so by default
(``normalize="chord"``) each is made dimensionless with the chord D = ||P_N − P0||:
O_J / D², O_κ · D², O_d / D, O_L / D — invariant under rigid motions and uniform scaling.
``normalize="none"`` gives the raw form the paper prints (without its unstated weights).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import overload

import numpy as np
from numpy.typing import ArrayLike

from .errors import OpahError

TERMS = ("jerk", "curvature", "distance", "length")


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
    metrics: Mapping[str, float], weights: ArrayLike, chord: float, normalize: str = "chord"
) -> float: ...
@overload
def op_value(
    metrics: Mapping[str, np.ndarray], weights: ArrayLike, chord: float, normalize: str = "chord"
) -> np.ndarray: ...
def op_value(
    metrics: Mapping[str, float] | Mapping[str, np.ndarray],
    weights: ArrayLike,
    chord: float,
    normalize: str = "chord",
) -> float | np.ndarray:
    """OP per sample, (S,) (or a float for the metrics of one curve, as from ``Curve.metrics``)."""
    op = objective_terms(metrics, chord, normalize) @ np.asarray(weights, dtype=float)
    return float(op) if np.ndim(op) == 0 else op
