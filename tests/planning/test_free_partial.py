"""A budget too short for the free family's first block: a partial first block, certified."""

from __future__ import annotations

import time

import numpy as np
import pytest

import opah
from opah.control_region import region_of
from opah.engine.free_block import FreeSweepSpec
from opah.engine.free_stream import FreeStream
from opah.engine.stream import BLOCK_SIZE
from opah.planning.free_family import PREFIX, prefix_sweep
from opah.planning.preload import preload


@pytest.mark.parametrize("sampling", ["uniform", "sobol"])
def test_a_shorter_free_stream_draws_the_first_rows_of_block_0(sampling):
    sc = opah.examples.scene("random_spheres").replace(candidates="free")
    root = np.random.SeedSequence(7)

    def stream(n):
        return FreeStream(
            root, n, sc.shape_box, region_of(sc), tuple(sc.start), tuple(sc.goal), sampling
        )

    full_shapes, full_polys = stream(10_000).draw(0)
    shapes, polys = stream(1000).draw(0)
    assert len(full_polys) == BLOCK_SIZE
    np.testing.assert_array_equal(shapes, full_shapes[:, :1000])
    np.testing.assert_array_equal(polys, full_polys[:1000])


def test_free_at_50_ms_returns_a_certified_path():
    preload()
    sc = opah.examples.scene("random_spheres").replace(candidates="free")
    opah.plan(sc, samples=500, seed=0)  # the core's first-call costs, outside the timing
    budget = 0.05
    for seed in range(3):
        t0 = time.perf_counter()
        r = opah.plan(sc, seed=seed, time_budget=budget)
        wall = time.perf_counter() - t0
        assert wall <= 1.2 * budget + 0.05
        assert r.ok, r.reason
        tb = r.settings["time_budget"]
        if "partial" in tb:  # a loaded machine may even fit the whole first block
            n = tb["partial"]
            assert 0 < n < BLOCK_SIZE and tb["curves"] == 2 * n and not tb["complete"]
        # The curve is the sampled one on its own polygon, and keeps the margin, certified.
        best = r.pair.best
        lower = opah.clearance(best, sc.obstacles, sc.tool_radius).lower_bound
        assert lower >= sc.margin
        # Its polygon is one of the samples drawn: regenerated from the stream, it matches
        # (within the partial block's first n rows when the block was cut short).
        stream = FreeSweepSpec.of(r.scenario, np.random.SeedSequence(seed)).stream
        if "partial" in tb:
            rows = stream.draw(0)[1][: tb["partial"]]
        else:  # whole blocks: as many as the curves evaluated fill
            blocks = -(-tb["curves"] // (2 * BLOCK_SIZE))
            rows = np.concatenate([stream.draw(b)[1] for b in range(blocks)])
        same = np.all(rows == best.control_points, axis=(1, 2))
        assert same.sum() == 1, "the best curve's polygon is not a drawn row of block 0"


def test_the_prefix_is_skipped_when_the_first_block_fits():
    sc = opah.examples.scene("random_spheres").replace(candidates="free")
    calls = []

    def sweep(s):
        calls.append(s.samples)
        return opah.engine.sweep(s, reducers=("counts",), deadline=time.perf_counter() + 60)

    # A minute left: the prefix's rate says the whole first block fits.
    assert prefix_sweep(sc, sweep, time.perf_counter() + 60.0) is None
    assert calls == [PREFIX]
    # No time left: the prefix is the result (its PREFIX samples).
    calls.clear()
    got = prefix_sweep(sc, sweep, time.perf_counter())
    assert got is not None and got[1] == PREFIX and calls == [PREFIX]
