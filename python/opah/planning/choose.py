"""Stage 5, choose: the pair candidate with the least OP_sum (Eq. 8)."""

from __future__ import annotations

from ..curve.bezier import Curve
from .candidates import Candidates
from .pair import Pair


def choose(scenario, table: Candidates, row: int | None = None, polygons=None) -> Pair | None:
    """The first row whose two curves share a cluster (rows are sorted by OP_sum), or None;
    ``row``: that row instead (a later stage's choice, e.g. the whole-arm check);
    ``polygons`` (K, 4, 3): each row's own polygon (the free family).

    The table needs the clustered columns (``is_candidate``): a missing one is a KeyError.
    The scenario's polygons and the table's λ are validated: the curves are built from them
    as they are."""
    rows = [i for i, c in enumerate(table["is_candidate"]) if c]
    if not rows:
        return None
    i = rows[0] if row is None else int(row)
    k = int(table["polygon"][i])
    p = scenario.polygons()[k] if polygons is None else polygons[i]
    return Pair(
        polygon=k,
        curve=Curve.of_checked(p, table["shape"][i], "any"),
        partner=Curve.of_checked(p, table["partner_shape"][i], "any"),
        op=float(table["op"][i]),
        partner_op=float(table["partner_op"][i]),
        clearance=float(table["clearance"][i]),
        partner_clearance=float(table["partner_clearance"][i]),
    )
