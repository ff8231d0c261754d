"""The CBC table (every polygon's λ = 0 curve): each row its own curve's values, bit for bit,
and each pass computed only when one of its columns is read."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import opah
from opah import _core
from opah.paper.examples import paper
from opah.planning import baseline
from opah.planning.baseline import cbc_table


def test_each_row_is_its_polygons_own_curve():
    sc = paper(1).replace(weights={"jerk": 0.3, "length": 0.5, "arc_jerk": 0.2})
    table = cbc_table(sc)
    polys = sc.polygons()
    zero = np.zeros((len(polys), 3))
    met = _core.batch_metrics_per_polygon(polys, zero, "any")
    for k, p in enumerate(polys):
        row = {n: float(met[n][k]) for n in opah.METRICS}
        assert table["op"][k] == sc.objective.op(row, p, np.zeros(3))  # the same bits
        c = opah.Curve(p, (0.0, 0.0, 0.0))
        want = sc.objective.op(c.metrics(), c.control_points, c.shape)
        assert table["op"][k] == pytest.approx(want, rel=1e-12)
    scene = sc.obstacles.core
    clear = _core.batch_clearance_per_polygon(polys, zero, scene, "any", sc.tool_radius, None)
    np.testing.assert_array_equal(table["clearance"], clear)
    assert (table["valid"] <= (clear >= sc.margin)).all()  # never "clear" when it is not


def test_each_pass_runs_when_its_columns_are_first_read(monkeypatch):
    sc = paper(1)
    calls = []
    real_clear, real_met = _core.batch_clearance_per_polygon, _core.batch_metrics_per_polygon

    def clear(*args):
        calls.append(args[-1])  # the margin: None for the exact minimum
        return real_clear(*args)

    def met(*args):
        calls.append("metrics")
        return real_met(*args)

    monkeypatch.setattr(baseline._core, "batch_clearance_per_polygon", clear)
    monkeypatch.setattr(baseline._core, "batch_metrics_per_polygon", met)
    table = cbc_table(sc)
    assert calls == [] and list(table) == list(baseline.COLUMNS)
    assert len(table["polygon"]) == len(sc.polygons()) and calls == []
    assert table["valid"].dtype == bool and calls == [sc.margin]
    length = table["length"]
    assert table["op"] is table["op"] and calls == [sc.margin, "metrics"]
    first = table["clearance"]
    assert table["clearance"] is first and calls == [sc.margin, "metrics", None]
    back = pickle.loads(pickle.dumps(cbc_table(sc)))
    assert type(back) is dict and list(back) == list(baseline.COLUMNS)
    np.testing.assert_array_equal(back["clearance"], first)
    np.testing.assert_array_equal(back["length"], length)


def test_the_margin_pass_takes_the_tool_radius_off():
    # A 0.4 tool on Example 1 at margin 1: rows on both sides of the margin, each row's
    # validity that of its exact clearance (tool radius off) wherever the two are not within
    # the certificate's tolerance of the margin.
    sc = paper(1).replace(tool_radius=0.4, margin=1.0)
    table = cbc_table(sc)
    polys = sc.polygons()
    zero = np.zeros((len(polys), 3))
    for k, p in enumerate(polys):
        c = opah.clearance(opah.Curve(p, zero[k]), sc.obstacles, sc.tool_radius)
        assert table["clearance"][k] == c.distance
    clear = np.asarray(table["clearance"])
    decided = np.abs(clear - sc.margin) > 1e-6
    assert decided.all() and 0 < (clear >= sc.margin).sum() < len(clear)
    np.testing.assert_array_equal(table["valid"], clear >= sc.margin)


def test_the_table_reads_as_its_columns():
    table = cbc_table(paper(1))
    assert repr(table) == f"CbcTable({dict(table.items())!r})"
    assert repr(table).startswith("CbcTable({'polygon': array([0, 1, 2")
