"""The curve: cubic Bézier curves with three shape parameters λ, their basis and metrics, the
boxes λ is drawn from, and the ruled and developable surfaces a pair of curves spans.

- :mod:`~.bezier`: :class:`Curve`, :func:`basis`, ``METRICS``;
- :mod:`~.shape`: :class:`ShapeBox`, :func:`sample_shapes`, the paper's boxes;
- :mod:`~.surface`: :class:`RuledSurface` (on :mod:`~.polynomial`'s helpers);
- :mod:`~.developable`: the developable partner of a curve;
- :mod:`~.smoothness`: :func:`batch_smoothness`, the arc-length jerk J and max κ (geometric
  metrics that compare curves of any polygon);
- :mod:`~.reference`: the slow, obviously-correct numpy reference the core is tested against.

The metrics of many λ at once, with a scene's clearance, are :func:`opah.batch_metrics`
(:mod:`opah.evaluate`), which joins the curve and the scene. Arrays are C-contiguous float64,
points (n, 3).
"""

from .bezier import ACCURACIES, METRICS, Curve, basis
from .developable import DevelopablePartner, best_developable_partner, developable_partner
from .shape import DOMAINS, NONNEGATIVE_BOX, PAPER_BOX, ShapeBox, sample_shapes
from .smoothness import SMOOTHNESS, batch_smoothness
from .surface import RELATIVE_TOLERANCE, RuledSurface, surface_summary

__all__ = [
    "ACCURACIES",
    "DOMAINS",
    "METRICS",
    "NONNEGATIVE_BOX",
    "PAPER_BOX",
    "RELATIVE_TOLERANCE",
    "SMOOTHNESS",
    "Curve",
    "DevelopablePartner",
    "RuledSurface",
    "ShapeBox",
    "basis",
    "batch_smoothness",
    "best_developable_partner",
    "developable_partner",
    "sample_shapes",
    "surface_summary",
]
