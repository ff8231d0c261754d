"""``plan(..., time_budget=S)``: anytime, within 20 % + 50 ms, and the same bits when it fits.

A behaviour test, not a speed target: the plan must stop near its budget whatever the sweep
would cost (10⁶ pairs on the paper's ten polygons take about ten seconds), and a budget that every
block fits in must give the unbudgeted result bit for bit.
"""

from __future__ import annotations

import subprocess
import sys
import time

import numpy as np
import pytest

import opah
from opah.engine import BLOCK_SIZE
from opah.paper.examples import paper


@pytest.fixture(scope="module")
def warm():
    # The first plan of a process imports the clustering back ends and spins up the core's
    # threads; the budget covers that too, but the test measures the planner, not imports.
    opah.plan(paper(1), samples=300)


@pytest.mark.parametrize("budget", [0.5, 1.5])
def test_the_budget_is_respected_and_what_ran_is_recorded(warm, budget):
    t0 = time.perf_counter()
    r = opah.plan(paper(1), samples=1_000_000, time_budget=budget)  # ~10 s unbudgeted
    wall = time.perf_counter() - t0
    assert wall <= 1.2 * budget + 0.05, wall
    tb = r.settings["time_budget"]
    assert tb["seconds"] == budget and tb["blocks_total"] == 10 * 123
    assert not tb["complete"] and tb["blocks"] == len(tb["done"]) < tb["blocks_total"]
    if r.ok:  # the best certified pair of the blocks that ran
        assert r.pair.best_clearance >= r.scenario.margin
        done = {tuple(kb) for kb in tb["done"]}
        rows = zip(r.candidates.polygon, r.candidates.sample // BLOCK_SIZE, strict=True)
        assert {(int(k), int(b)) for k, b in rows} <= done  # only blocks that ran
    else:
        assert "time budget" in r.reason


def test_a_budget_that_fits_gives_the_unbudgeted_bits(warm):
    r = opah.plan(paper(2), samples=2000, time_budget=60.0)
    r0 = opah.plan(paper(2), samples=2000)
    assert r.settings["time_budget"]["complete"]
    assert r.candidates == r0.candidates and r.best == r0.best
    np.testing.assert_array_equal(r.linkage, r0.linkage)
    assert "time_budget" not in r0.settings


@pytest.mark.parametrize("bad", [0, -1.0, float("nan"), float("inf"), "1", True])
def test_a_bad_budget_names_the_argument(bad):
    with pytest.raises(opah.OpahError, match="time_budget"):
        opah.plan(paper(1), samples=10, time_budget=bad)


def test_cli_time_budget(tmp_path):
    run = [sys.executable, "-m", "opah", "plan", "--samples", "100000", "--quiet"]
    r = subprocess.run([*run, "--time-budget", "0"], capture_output=True, text=True)
    assert r.returncode in (1, 2) and "--time-budget" in r.stderr and r.stdout == ""
    r = subprocess.run([*run, "--time-budget", "2"], capture_output=True, text=True, timeout=60)
    assert r.returncode in (0, 2), r.stderr  # ok, or infeasible within the budget (exit 2)
    assert "time budget 2 s:" in r.stdout
