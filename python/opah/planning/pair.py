"""The chosen pair (r_i, r_i*) of one polygon."""

from __future__ import annotations

from dataclasses import dataclass

from ..curve import Curve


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

    @property
    def best(self) -> Curve:
        """The member with the smaller OP (Eq. 8)."""
        return self.curve if self.op <= self.partner_op else self.partner

    @property
    def other(self) -> Curve:
        """The member that is not :attr:`best`."""
        return self.partner if self.op <= self.partner_op else self.curve

    @property
    def best_op(self) -> float:
        return min(self.op, self.partner_op)

    @property
    def best_clearance(self) -> float:
        return self.clearance if self.op <= self.partner_op else self.partner_clearance

    @property
    def other_clearance(self) -> float:
        return self.partner_clearance if self.op <= self.partner_op else self.clearance
