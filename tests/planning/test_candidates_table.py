"""The candidates table (opah.planning.candidates) and the ranked rows (opah.planning.rank):
the CSV read back by pandas, the mapping's keys and errors, equality, and a slice of the kept
pairs. Each check was added for a mutant that `make mutate` reported as surviving."""

from __future__ import annotations

import io

import numpy as np
import pandas as pd
import pytest

import opah
from opah.paper.examples import paper
from opah.planning.candidates import PAIR_COLUMNS, Candidates
from opah.planning.rank import rank
from opah.planning.screen import screen


@pytest.fixture(scope="module")
def table() -> Candidates:
    return opah.plan(paper(1), samples=300, seed=3).candidates


def test_the_csv_reads_back_as_the_table_column_by_column(table):
    back = pd.read_csv(io.StringIO(table.csv()))
    flat = table.flat()
    assert list(back.columns) == list(flat) and len(back) == table.rows
    for name, column in flat.items():
        if column.dtype == bool:  # written as 1 / 0
            assert back[name].tolist() == column.astype(int).tolist()
        elif column.dtype.kind == "i":  # written as integers, not floats
            assert back[name].dtype.kind == "i" and back[name].tolist() == column.tolist()
        else:  # repr(float): the same double
            assert np.array_equal(back[name].to_numpy(), column)
    assert table.is_candidate.any() and not table.is_candidate.all()  # both 1 and 0 written


def test_the_csv_has_one_line_per_row_after_its_header(table):
    lines = table.csv().split("\n")
    assert len(lines) == table.rows + 2 and lines[-1] == ""
    assert lines[0].split(",")[0] == "polygon"
    assert Candidates().csv() == "\n"  # no column: an empty header line and no row


def test_a_free_table_splits_a_and_b_into_three_columns_each():
    a, b = np.array([[1.0, 2.0, 3.0]]), np.array([[4.0, 5.0, 6.5]])
    t = Candidates(polygon=np.array([0]), a=a, b=b, is_candidate=np.array([False]))
    assert t.csv() == "polygon,a_1,a_2,a_3,b_1,b_2,b_3,is_candidate\n0,1.0,2.0,3.0,4.0,5.0,6.5,0\n"


def test_the_mapping_holds_the_columns_present_and_refuses_other_keys(table):
    present = [c for c in (*PAIR_COLUMNS, "sample") if getattr(table, c) is not None]
    assert len(table) == len(present) == 14 and set(table) == set(present)
    for key in ("a", "nope", "__class__", "_fmt"):
        with pytest.raises(KeyError) as e:
            table[key]
        assert e.value.args == (key,)
    with pytest.raises(KeyError):
        table[0]  # type: ignore[index]


def test_tables_are_equal_only_with_the_same_columns_and_values(table):
    same = Candidates.from_mapping({k: np.array(v, copy=True) for k, v in table.items()})
    assert same == table and dict(table.items()).keys() == same.keys()
    assert table != table.replace(op=table.op + 1.0)
    assert table != table.replace(cluster=None)


def test_ranked_rows_slice_every_field_of_the_kept_pairs():
    sc = paper(1).replace(samples=400)
    swept = screen(sc, keep=50, sampling="uniform", seed=np.random.SeedSequence(7))
    ranked = rank(swept.best)
    part = ranked.rows(3, 11)
    assert len(part) == 8 and len(ranked) == 50
    for name in ("polygon", "sample", "shape", "partner_shape", "op", "partner_op"):
        assert np.array_equal(getattr(part, name), getattr(ranked, name)[3:11])
    assert np.array_equal(part.op_sum, ranked.op_sum[3:11])
    for side in ("features", "partner_features"):
        whole, cut = getattr(ranked, side), getattr(part, side)
        assert cut.keys() == whole.keys()
        for n, v in whole.items():
            assert np.array_equal(cut[n], v[3:11])
