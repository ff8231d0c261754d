"""`opah plan`'s status line: what the plan evaluated (the chord's one curve, a budgeted
sweep's completed blocks, a full sweep's curves), in correct English."""

from __future__ import annotations

import subprocess
import sys

import opah
from opah.cli.plan import format_plan
from opah.engine.stream import BLOCK_SIZE
from opah.paper.examples import paper

CHORD = """start = [0, 0, 0]
goal = [10, 0, 0]
margin = 0.5
[[obstacles]]
type = "point"
at = [5, 3, 0]
[[obstacles]]
type = "point"
at = [6, -3, 0]
"""


def _status(text: str) -> str:
    return text.rstrip().splitlines()[-1]


def test_the_chord_is_one_curve(tmp_path):
    f = tmp_path / "chord.toml"
    f.write_text(CHORD)
    r = subprocess.run(
        [sys.executable, "-m", "opah.cli", "plan", str(f), "--quiet"],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    line = _status(r.stdout)
    assert line.startswith("status: ok   (the chord: 1 curve in "), line
    assert "curves" not in line


def test_a_full_sweep_counts_every_curve():
    r = opah.plan(paper(1), samples=300)
    # 10 polygons of Example 1, two curves per pair.
    assert len(r.scenario.index_pairs()) == 10
    assert _status(format_plan(r)).startswith("status: ok   (6,000 curves in ")


def test_a_budgeted_sweep_counts_what_it_evaluated():
    sc = paper(1)
    r = opah.plan(sc, time_budget=0.15)
    budget = r.settings["time_budget"]
    # Independently: 10⁴ pairs per polygon are one block of BLOCK_SIZE and one of the rest.
    rows = {0: BLOCK_SIZE, 1: sc.samples - BLOCK_SIZE}
    curves = 2 * sum(rows[b] for _, b in budget["done"])
    assert budget["curves"] == curves
    total = 2 * sc.samples * 10
    assert r.settings["curves"] == total
    line = _status(format_plan(r))
    if curves < total:
        assert f"({curves:,} curves of {total:,} evaluated in " in line, line
    else:
        assert f"({total:,} curves evaluated in " in line, line
    # Whatever the machine's speed: a partial sweep never reports the sweep's total.
    partial = {**r.settings, "time_budget": {**budget, "curves": 2 * rows[1]}}
    fake = type("R", (), {"settings": partial, "path": None})()
    from opah.cli.plan import work_done

    assert work_done(fake) == f"{2 * rows[1]:,} curves of {total:,} evaluated"
