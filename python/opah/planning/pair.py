"""The chosen pair (r_i, r_i*) of one polygon."""

from __future__ import annotations

from dataclasses import dataclass

from ..curve.bezier import Curve


@dataclass(frozen=True)
class Pair:
    """The chosen pair (r_i, r_i*) of one polygon: both curves, their OP and clearance.

    Attributes:
        polygon: 0-based index of the candidate polygon.
        curve, partner: r(λ) and r(λ*).
        op, partner_op: their OP (Eq. 7).
        clearance, partner_clearance: certified clearance (scenario units, tool radius off).
    """

    polygon: int
    curve: Curve
    partner: Curve
    op: float
    partner_op: float
    clearance: float
    partner_clearance: float

    @property
    def op_sum(self) -> float:
        return self.op + self.partner_op

    # The flip, decided here once: every "best"/"other" below and every front end that names
    # the optimal curve (r_k or r_{k+m}) reads it.
    @property
    def best_is_partner(self) -> bool:
        """Whether the optimal member (smaller OP, Eq. 8; a tie keeps r(λ)) is the partner."""
        return self.partner_op < self.op

    @property
    def best(self) -> Curve:
        """The member with the smaller OP (Eq. 8)."""
        return self.partner if self.best_is_partner else self.curve

    @property
    def other(self) -> Curve:
        """The member that is not :attr:`best`."""
        return self.curve if self.best_is_partner else self.partner

    @property
    def best_op(self) -> float:
        return self.partner_op if self.best_is_partner else self.op

    @property
    def other_op(self) -> float:
        return self.op if self.best_is_partner else self.partner_op

    @property
    def best_clearance(self) -> float:
        return self.partner_clearance if self.best_is_partner else self.clearance

    @property
    def other_clearance(self) -> float:
        return self.clearance if self.best_is_partner else self.partner_clearance
