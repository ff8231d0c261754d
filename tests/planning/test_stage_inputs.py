"""What plan() hands its stages: the options' clock (opah.planning.plan_options), the sweep's
seed, sampling, threads and executor (opah.planning.screen), the free family's polygons and
reason, and the partial first block's arithmetic (opah.planning.free_family). Each check was
added for a mutant that `make mutate` reported as surviving."""

from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import opah
from opah import OpahError
from opah.control_region import region_of
from opah.engine.stream import BLOCK_SIZE
from opah.paper.examples import paper
from opah.planning.free_family import (
    PREFIX,
    candidate_polygons,
    cbc_polygons,
    free_reason,
    prefix_sweep,
)
from opah.planning.plan_options import PlanOptions


def _options(**kw) -> PlanOptions:
    now = time.perf_counter()
    base = dict(
        seed=None,
        refine=False,
        progress=None,
        keep=10,
        clusters=None,
        distance=None,
        method="ward",
        sampling="uniform",
        executor=None,
        threads=None,
        arm_clearance=None,
        arm_options={},
        time_budget=None,
        t_start=now,
        t_plan=now,
    )
    return PlanOptions(**{**base, **kw})


def test_the_budget_left_counts_from_the_plans_start():
    o = _options(time_budget=5.0, t_plan=time.perf_counter() - 1.0)
    assert 3.9 < o.left(1e-3) <= 4.0  # 5 s less the second already spent
    assert o.left(4.5) == 4.5  # at least what is asked
    late = _options(time_budget=1.0, t_plan=time.perf_counter() - 2.0)
    assert late.left(0.25) == 0.25
    assert _options().left(1.0) is None  # no budget


def test_a_restart_takes_the_new_budget_and_restarts_the_clock():
    o = _options(time_budget=5.0, t_start=time.perf_counter() - 3.0)
    before = time.perf_counter()
    r = o.restarted(1.5)
    assert r.time_budget == 1.5 and before <= r.t_start <= time.perf_counter()
    assert r.t_plan == o.t_plan  # the total still counts from plan()


def test_the_total_is_the_seconds_since_plan_and_keeps_the_preload():
    o = _options(t_plan=time.perf_counter() - 1.0)
    out = o.total({"sweep": 0.25})
    assert out["sweep"] == 0.25 and 1.0 <= out["total"] < 1.0 + 60.0
    assert "preload" not in out
    assert _options(preload=0.125).total({})["preload"] == 0.125


def test_the_seed_and_sampling_given_to_plan_reach_the_sweep():
    sc = paper(1).replace(samples=300, seed=1)
    given = opah.plan(sc, seed=np.random.SeedSequence(99), keep=20)
    assert given.candidates == opah.plan(sc.replace(seed=99), keep=20).candidates
    assert given.candidates != opah.plan(sc, keep=20).candidates
    sobol = opah.plan(sc, sampling="sobol", keep=20)
    assert sobol.settings["sampling"] == "sobol"
    assert sobol.candidates != opah.plan(sc, keep=20).candidates


def test_the_threads_and_executor_given_to_plan_reach_the_sweep():
    sc = paper(1).replace(samples=200)
    with pytest.raises(OpahError, match="threads"):
        opah.plan(sc, threads=0)

    class Counting(ThreadPoolExecutor):
        submitted = 0

        def submit(self, *args, **kwargs):
            Counting.submitted += 1
            return super().submit(*args, **kwargs)

    with Counting(max_workers=2) as pool:
        r = opah.plan(sc, executor=pool, keep=20)
    assert Counting.submitted > 0 and r.candidates == opah.plan(sc, keep=20).candidates


def test_the_free_reason_names_the_polygons_drawn():
    sc = paper(1).replace(candidates="free", samples=321, margin=0.5)
    region = region_of(sc).describe()
    want = (
        f"no pair of the {{n}} free polygons (A, B drawn in the {region}) keeps the margin 0.5; "
        "set control_region, draw more samples, or give via points"
    )
    assert free_reason(sc) == want.format(n=321)
    assert free_reason(sc, 256) == want.format(n=256)


def test_a_paper_results_polygons_are_the_scenarios():
    r = opah.plan(paper(1).replace(samples=300), keep=20)
    polys = r.scenario.polygons()
    got = candidate_polygons(r)
    assert got.shape == (r.candidates.rows, 4, 3)
    assert np.array_equal(got, polys[r.candidates.polygon])
    assert np.array_equal(cbc_polygons(r), polys)  # every polygon's CBC, not the pair's


class _Swept:
    def __init__(self) -> None:
        self.stats = {"complete": True}


def test_a_partial_first_block_sweeps_what_fits_in_80_percent_of_the_time_left(monkeypatch):
    # A clock that reads 0 before the prefix, PREFIX ms after it (1 ms a sample) and then
    # 2 s before the deadline: 0.8 × 2 s at 1 ms a sample is 1600 samples.
    sc = opah.examples.scene("random_spheres").replace(candidates="free", samples=10 * BLOCK_SIZE)
    reads = iter([0.0, PREFIX * 1e-3, 10.0 - 2.0])
    monkeypatch.setattr(time, "perf_counter", lambda: next(reads))
    calls = []

    def run(s):
        calls.append(s.samples)
        return _Swept()

    got = prefix_sweep(sc, run, 10.0)
    assert calls == [PREFIX, 1600] and got is not None and got[1] == 1600
