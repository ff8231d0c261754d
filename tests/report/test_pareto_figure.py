"""The report's Pareto figures: the front's points and the chosen pair, where they belong."""

from __future__ import annotations

import os
import subprocess
import sys
from itertools import combinations

import numpy as np
import pytest

import opah
from opah.paper.examples import paper
from opah.report import report_html
from opah.report.pareto import pair_objectives, parallel_figure, pareto_figure

pytest.importorskip("plotly")  # the figures import it when they are drawn
CLI = [sys.executable, "-m", "opah.cli"]


@pytest.fixture(scope="module")
def planned():
    sc = paper(1, candidates=[[0, 1], [14, 15]], samples=1500, seed=5)
    result = opah.plan(sc)
    front = opah.sweep(result.scenario, reducers=("counts", "pareto")).pareto
    return result, front


def test_the_chosen_pair_is_marked_with_its_own_metrics(planned):
    result, _ = planned
    obj, names = pair_objectives(result)
    for row, curve in zip(obj, (result.pair.best, result.pair.other), strict=True):
        m = curve.metrics()  # the curve's own evaluation, not the batch call
        want = [m["jerk_energy"], m["curvature_energy"], m["distance_objective"], m["length"]]
        assert row == pytest.approx(want, rel=1e-9)
    assert names == opah.report.figures.pair_names(result)


def test_projections_hold_the_front_and_the_stars(planned):
    result, front = planned
    marked, names = pair_objectives(result)
    fig = pareto_figure(front, marked, names)
    points = [t for t in fig.data if t.legendgroup == "front"]
    stars = [t for t in fig.data if t.legendgroup.startswith("marked")]
    assert len(points) == 6 and len(stars) == 12
    for t, (i, j) in zip(points, combinations(range(4), 2), strict=True):
        assert np.array_equal(t.x, front.objectives[:, i])
        assert np.array_equal(t.y, front.objectives[:, j])
    for n, (i, j) in enumerate(combinations(range(4), 2)):
        for m in range(2):
            s = stars[2 * n + m]
            assert (s.x[0], s.y[0]) == (marked[m, i], marked[m, j])
            assert s.name == names[m]


def test_parallel_coordinates_flag_the_marked_curves(planned):
    result, front = planned
    marked, _ = pair_objectives(result)
    fig = parallel_figure(front, marked)
    pc = fig.data[0]
    assert len(pc.dimensions) == 4
    assert list(pc.line.color) == [0.0] * len(front) + [1.0, 1.0]
    for d, dim in enumerate(pc.dimensions):
        vals = np.concatenate([front.objectives[:, d], marked[:, d]])
        got = np.asarray(dim.values)
        assert np.allclose(got, np.log10(vals) if "log10" in dim.label else vals, rtol=0, atol=0)


def test_the_report_page_holds_both_figures(planned):
    result, front = planned
    page = report_html(result, front=front)
    assert "Pareto front of the valid curves" in page and "ε-dominance archive" in page
    assert 'id="pareto"' in page and 'id="parcoords"' in page
    assert "Pareto front" not in report_html(result)


def test_opah_report_pareto_writes_the_page(planned, tmp_path):
    result, _ = planned
    result.write(tmp_path / "run")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    r = subprocess.run(
        [
            *CLI,
            "report",
            str(tmp_path / "run" / "result.json"),
            "--out",
            str(tmp_path / "r.html"),
            "--pareto",
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=600,
    )
    assert r.returncode == 0, r.stderr
    page = (tmp_path / "r.html").read_text()
    assert 'id="parcoords"' in page
