"""A sweep over many polygons, their blocks batched several polygons to a core call, on a
spawn process pool and on a LocalCluster: bitwise the in-process result.

Small on purpose (a few seconds on two loaded cores): 24 random points, every ordered pair
of them a polygon (552), 100 pairs each (too few for λ-cells), so one block per polygon and
81 polygons to a batch: 7 batches. A reducer of this module records, on the workers, how many
polygons the blocks it saw held.
"""

from __future__ import annotations

import multiprocessing
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest
from engine_sweeps import many_polygons

import opah
from opah.engine.free_block import sweep_spec
from opah.engine.reducers import Reducer
from opah.engine.stream import BLOCK_SIZE, root_seed
from opah.engine.sweep import DEFAULT_REDUCERS
from opah.scenario import Scenario

POINTS, SAMPLES = 24, 100
BATCH = BLOCK_SIZE // SAMPLES  # polygons to a batch: 81


class PolygonsPerBlock(Reducer):
    """The most polygons one block the reducers saw held (a batch holds several)."""

    name = "polygons_per_block"

    def empty(self, spec) -> int:
        return 0

    def block(self, data) -> int:
        return len(np.unique(data.row_polygon))

    def merge(self, a: int, b: int) -> int:
        return max(a, b)


def _scenario() -> Scenario:
    return many_polygons(POINTS, SAMPLES)


def _sweep(executor=None, threads=None):
    reducers = (*DEFAULT_REDUCERS, PolygonsPerBlock())
    return opah.sweep(_scenario(), executor=executor, threads=threads, reducers=reducers)


@pytest.fixture(scope="module")
def reference():
    spec = sweep_spec(_scenario(), root_seed(1), "uniform", BLOCK_SIZE)
    assert spec.n_polygons == POINTS * (POINTS - 1)
    assert spec.stream.blocks_per_polygon == 1
    assert spec.batch_blocks == BATCH
    return _sweep(threads=1)


def _check(got, reference) -> None:
    assert got == reference  # every reducer's value, the recording one's too
    # The workers ran batches of BATCH polygons, in tasks of whole batches (fewer tasks than
    # batches plus the lanes' remainders).
    assert got.parts["polygons_per_block"] == BATCH
    assert 2 <= got.stats["tasks"] <= -(-reference.stats["blocks"] // BATCH) + 2


def test_in_process_batches_hold_many_polygons(reference):
    assert reference.parts["polygons_per_block"] == BATCH
    assert reference.stats["blocks"] == POINTS * (POINTS - 1)
    assert reference.pareto is not None and len(reference.pareto) > 0
    assert int(reference.counts.valid_curves.sum()) > 0


def test_a_spawn_process_pool_gives_the_in_process_result(reference):
    ctx = multiprocessing.get_context("spawn")  # the parent's rayon threads must not be forked
    with ProcessPoolExecutor(2, mp_context=ctx) as ex:
        got = _sweep(executor=ex)
    assert got.stats["executor"] == "ProcessPoolExecutor"
    _check(got, reference)


def test_a_local_cluster_gives_the_in_process_result(reference):
    pytest.importorskip("distributed")
    from opah.engine.local import local_cluster

    with local_cluster(2, dashboard_address=None) as client:
        got = _sweep(executor=client)
    assert got.stats["executor"] == "dask" and got.stats["workers"] == 2
    _check(got, reference)
