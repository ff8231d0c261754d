"""The path lengths the paper prints in Tables I–IV and VI, recomputed from its λ.

The paper prints λ and L to 4 decimals. A printed L can therefore differ from the exact
length of the printed λ by up to 5e-5 (rounding of L) plus Σ_k |∂L/∂λ_k| · 5e-5 (rounding of
each λ_k). Every row must reproduce within that bound, except the rows listed in
KNOWN_MISMATCHES, whose deviations exceed it (a typo or an unrounded λ in the paper, most
likely); those are asserted to stay at their measured deviation so a change is noticed.
"""

from __future__ import annotations

import numpy as np
import pytest

import opah
from paper_rows import polygon, row_of

# (table, curve, λ) -> measured opah − paper length.
KNOWN_MISMATCHES = {
    ("I", "r_14", (-0.8642, 1.4347, 0.1313)): -0.00029,
    ("I", "r_14", (-1.3085, 1.5329, -1.2209)): -0.00015,
    ("I", "r_14", (-1.2134, 0.8085, 0.8449)): -0.00019,
    ("III", "r_7", (-0.9868, 1.7002, -0.523)): 0.00012,
    ("III", "r_17", (-1.6664, 1.3408, -0.441)): 0.00015,
}


def _rows(tables, name):
    t = tables[name]
    for r in t["rows"]:
        yield r["curve"], tuple(r["shape"]), r["length"]
        if t["kind"] == "pairs":
            yield r["partner"], tuple(r["partner_shape"]), r["partner_length"]


def _rounding_bound(p, lam):
    c = opah.Curve(p, lam, domain="any")
    h = 1e-6
    grad = [
        (opah.Curve(p, np.add(lam, h * np.eye(3)[k]), domain="any").length() - c.length()) / h
        for k in range(3)
    ]
    return c.length(), 5e-5 + 5e-5 * float(np.abs(grad).sum()) + 1e-9


@pytest.mark.parametrize("table", ["I", "II", "III", "IV", "VI"])
def test_table_lengths(table, paper_examples, paper_tables):
    example = paper_tables[table]["example"]
    checked = 0
    for curve, lam, printed in _rows(paper_tables, table):
        p = polygon(paper_examples, example, row_of(curve))
        length, bound = _rounding_bound(p, lam)
        key = (table, curve, tuple(round(v, 4) for v in lam))
        if key in KNOWN_MISMATCHES:
            assert length - printed == pytest.approx(KNOWN_MISMATCHES[key], abs=1e-5)
        else:
            assert abs(length - printed) <= bound, (table, curve, lam, length, printed)
        checked += 1
    assert checked >= 6


def test_design_reference_values(paper_examples):
    """The independently checked values of docs/design.md §1, to the 4 printed decimals."""
    cases = [
        (1, 4, (0, 0, 0), 31.2615),
        (1, 4, (-1.2258, 0.2262, 0.3796), 30.1093),
        (1, 4, (-1.8642, -0.9999, 2.9999), 28.7115),
        (1, 1, (0.9392, 0.3166, -1.5555), 36.1084),
        (2, 5, (0, 0, 0), 17.1289),
        (2, 5, (-0.3504, -0.5651, 1.4121), 17.0149),
        (3, 5, (0, 0, 0), 51.9499),
        (3, 5, (-1.7566, 1.7882, 1.1029), 51.2033),
    ]
    for ex, row, lam, length in cases:
        c = opah.Curve(polygon(paper_examples, ex, row), lam, domain="any")
        assert round(c.length(), 4) == length


def test_table_v_matches_example_1_not_example_3(paper_examples, paper_tables):
    """docs/design.md §1: Table V's lengths belong to Example 1's polygons."""
    ex1 = ex3 = 0
    for curve, lam, printed in _rows(paper_tables, "V"):
        row = row_of(curve)
        l1 = opah.Curve(polygon(paper_examples, 1, row), lam, domain="any").length()
        l3 = opah.Curve(polygon(paper_examples, 3, row), lam, domain="any").length()
        ex1 += abs(l1 - printed) < 1e-3
        ex3 += abs(l3 - printed) < 1e-3
    assert ex1 >= 12 and ex3 == 0
