"""Re-evaluates the λ the paper publishes (Tables I–VI) with opah and compares the lengths.

The paper prints λ and L to 4 decimals, so a printed length can differ from the exact
length of the printed λ by 5e-5 (its own rounding) plus Σ_k |∂L/∂λ_k| · 5e-5 (the rounding
of each λ_k): that is the bound each row is checked against.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..curve.bezier import Curve
from .datafiles import tables
from .examples import polygon

TABLES_OF_EXAMPLE = {1: ("I", "II"), 2: ("III", "IV"), 3: ("V", "VI")}

NOTES = {
    "V": (
        "Table V does not belong to Example 3's polygons: its lengths match Example 1's "
        "polygons (the same rows), evaluated here as such."
    ),
}

OP_NOTE = (
    "OP values cannot be reproduced: the paper never states the weights α of Eq. 7 nor any "
    "scaling of its four terms, so only lengths are compared."
)


@dataclass(frozen=True)
class Row:
    table: str
    curve: str
    shape: tuple[float, float, float]
    paper_length: float
    length: float
    bound: float

    @property
    def difference(self) -> float:
        return self.length - self.paper_length

    @property
    def within(self) -> bool:
        return abs(self.difference) <= self.bound


def _bound(p, lam) -> tuple[float, float]:
    c = Curve(p, lam, domain="any")
    h = 1e-6
    grad = [
        (Curve(p, np.add(lam, h * np.eye(3)[k]), domain="any").length() - c.length()) / h
        for k in range(3)
    ]
    return c.length(), 5e-5 + 5e-5 * float(np.abs(grad).sum())


def rows(table: str) -> list[Row]:
    """Every curve of a paper table, recomputed (Table V on Example 1's polygons)."""
    t = tables()[table]
    example = 1 if table == "V" else t["example"]
    out = []
    for r in t["rows"]:
        items = [(r["curve"], r["shape"], r["length"])]
        if t["kind"] == "pairs":
            items.append((r["partner"], r["partner_shape"], r["partner_length"]))
        for name, lam, printed in items:
            length, bound = _bound(polygon(example, name), lam)
            out.append(Row(table, name, tuple(lam), printed, length, bound))
    return out


def report(examples=(1, 2, 3)) -> tuple[str, int]:
    """The text of ``opah reproduce`` and the number of rows outside their bound."""
    lines = []
    outside = 0
    for ex in examples:
        for table in TABLES_OF_EXAMPLE[ex]:
            lines.append(f"Table {table} (Example {ex})")
            if table in NOTES:
                lines.append("  note: " + NOTES[table])
            lines.append(
                f"  {'curve':6s} {'λ1':>8s} {'λ2':>8s} {'λ3':>8s} {'paper L':>9s} {'opah L':>11s} {'diff':>9s}  ok"
            )
            for r in rows(table):
                mark = "yes" if r.within else f"NO (> {r.bound:.1e})"
                outside += not r.within
                lam = " ".join(f"{v:8.4f}" for v in r.shape)
                lines.append(
                    f"  {r.curve:6s} {lam} {r.paper_length:9.4f} {r.length:11.6f} {r.difference:+9.5f}  {mark}"
                )
            lines.append("")
    lines.append("note: " + OP_NOTE)
    lines.append(
        "'ok' means |diff| ≤ 5e-5 + Σ|∂L/∂λ_k|·5e-5, the rounding of the paper's 4 printed decimals."
    )
    return "\n".join(lines), outside
