"""The comparison of a plan's optimal curve with its pair, the refined curve and the classical
curve (CBC, λ = 0) of the same polygon, as the paper's Tables II, IV and VI.

One definition for every front end: ``opah plan``'s table, ``opah motion``'s names, the
figures' labels and the HTML report all read :func:`comparison`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

from .pair import Pair

__all__ = ["Comparison", "ComparisonRow", "comparison"]


@dataclass(frozen=True)
class ComparisonRow:
    """One row: ``label`` ("r_14 (optimal)", "r_4 (its pair)", "refined", "refined (no
    gain)", "CBC"), ``name`` (the curve's r_k, None for the refined curve and the CBC),
    ``shape`` (λ1, λ2, λ3), ``length`` and ``clearance`` in scenario units, ``op`` (Eq. 7)."""

    label: str
    name: str | None
    shape: tuple[float, float, float]
    length: float
    op: float
    clearance: float

    def to_dict(self) -> dict:
        """label, shape, length, op, clearance (the keys of ``opah.report.comparison_rows``)."""
        return {
            "label": self.label,
            "shape": self.shape,
            "length": self.length,
            "op": self.op,
            "clearance": self.clearance,
        }


@dataclass(frozen=True)
class Comparison:
    """The optimal curve of the chosen pair against the rest (see :func:`comparison`).

    Attributes:
        polygon: 0-based index of the chosen pair's polygon.
        optimal, pair: the pair's member with the smaller OP and the other one.
        refined: the continuously refined curve, None unless refinement ran.
        cbc: the classical curve of the same polygon; ``cbc_valid`` whether it keeps the
            clearance margin.
    """

    polygon: int
    optimal: ComparisonRow
    pair: ComparisonRow
    refined: ComparisonRow | None
    cbc: ComparisonRow
    cbc_valid: bool

    @property
    def rows(self) -> tuple[ComparisonRow, ...]:
        """optimal, pair, refined (when present), CBC: the table's rows in order."""
        rows = (self.optimal, self.pair, self.refined, self.cbc)
        return tuple(r for r in rows if r is not None)


class ComparedPlan(Protocol):
    """What :func:`comparison` reads of a plan (an :class:`opah.PlanResult` has it all)."""

    @property
    def pair(self) -> Pair | None: ...
    @property
    def refinement(self) -> Any: ...
    @property
    def cbc(self) -> Any: ...
    def curve_name(self, polygon: int, partner: bool = False) -> str: ...


def comparison(result: ComparedPlan) -> Comparison | None:
    """The comparison of a plan's chosen pair (None when the plan has no pair).

    Lengths are recomputed with :meth:`opah.Curve.length`; OP and clearance are the
    planner's. The names are :meth:`PlanResult.curve_name`'s, the optimal member chosen by
    :attr:`Pair.best_is_partner`.
    """
    pr = result.pair
    if pr is None:
        return None
    k = pr.polygon
    flip = pr.best_is_partner
    name, other = result.curve_name(k, flip), result.curve_name(k, not flip)
    optimal = ComparisonRow(
        f"{name} (optimal)",
        name,
        _shape(pr.best.shape),
        pr.best.length(),
        pr.best_op,
        pr.best_clearance,
    )
    pair = ComparisonRow(
        f"{other} (its pair)",
        other,
        _shape(pr.other.shape),
        pr.other.length(),
        pr.other_op,
        pr.other_clearance,
    )
    refined = None
    ref = result.refinement
    if ref is not None:
        refined = ComparisonRow(
            ("refined, A B λ" if ref.get("mode") == "joint" else "refined")
            + ("" if ref.improved else " (no gain)"),
            None,
            _shape(ref.shape),
            float(ref.length),
            float(ref.op),
            float(ref.clearance),
        )
    cbc = result.cbc
    cbc_row = ComparisonRow(
        "CBC",
        None,
        (0.0, 0.0, 0.0),
        float(cbc["length"][k]),
        float(cbc["op"][k]),
        float(cbc["clearance"][k]),
    )
    return Comparison(k, optimal, pair, refined, cbc_row, bool(cbc["valid"][k]))


def _shape(v) -> tuple[float, float, float]:
    a, b, c = (float(x) for x in v)
    return (a, b, c)
