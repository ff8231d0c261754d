"""How the route stage ranks its candidate paths (the blends and the single cubic of every
route it fitted, :mod:`opah.planning.route`): the smoothest among the nearly shortest.

Every candidate is certified (clearance ≥ margin + tool radius). Among them, those at most
:data:`LENGTH_SLACK` longer than the shortest are *eligible*, and the eligible one with the
least ∫κ² ds wins (ties: the shorter, then the earlier). So the kept path is never more than
1.5 % longer than the shortest certified path the stage fitted, and it is the smoothest of
those. A time budget that fits more candidates (a superset: a longer budget reaches every
route checkpoint of a shorter one, :data:`opah.planning.route_search.CHECKPOINTS`) never
returns a rougher path unless it found one shorter by more than the slack, and never a
longer one than (1 + slack) × the shortest it had.
"""

from __future__ import annotations

from collections.abc import Sequence

__all__ = ["LENGTH_SLACK", "best_candidate"]

#: How much longer than the shortest candidate an eligible candidate may be (relative).
LENGTH_SLACK = 0.015


def best_candidate(lengths: Sequence[float], energies: Sequence[float]) -> int:
    """The index of the winning candidate, from their lengths and ∫κ² ds (equal lengths,
    at least one).

    >>> best_candidate([1.00, 1.01, 1.10], [9.0, 2.0, 0.5])
    1
    """
    if len(lengths) != len(energies) or not lengths:
        raise ValueError("best_candidate: one length and one energy per candidate, ≥ 1")
    shortest = min(lengths)
    eligible = [i for i, ell in enumerate(lengths) if ell <= (1.0 + LENGTH_SLACK) * shortest]
    return min(eligible, key=lambda i: (energies[i], lengths[i], i))
