"""Fixtures the sweep tests share: sweeps in small blocks (many blocks on a small sweep), the
single-threaded reference of a module's ``scenario``, a real Dask LocalCluster, and the checks
that threads, a spawn process pool and the cluster give that reference bit for bit."""

from __future__ import annotations

import multiprocessing
from concurrent.futures import ProcessPoolExecutor

import pytest
from engine_sweeps import BLOCK, reducers

import opah
from opah.engine.local import NO_DASHBOARD


@pytest.fixture(scope="session")
def small_sweep():
    """``run(sc, **kw)``: ``opah.sweep`` in blocks of :data:`BLOCK` with the counts, summary,
    front and best-K reducers (``k`` keyword, default 25) unless ``reducers`` is given."""

    def run(sc, k: int = 25, **kw):
        kw.setdefault("reducers", reducers(k))
        return opah.sweep(sc, block_size=BLOCK, **kw)

    return run


@pytest.fixture(scope="module")
def reference(request, scenario, small_sweep):
    """The module's ``scenario`` swept on one thread (best K = the module's ``BEST_K``)."""
    return small_sweep(scenario, getattr(request.module, "BEST_K", 25), threads=1)


@pytest.fixture(scope="module")
def dask_client():
    distributed = pytest.importorskip("distributed")
    with (
        distributed.LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            scheduler_kwargs=NO_DASHBOARD,  # its HTTP routes off the default port 8787
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        yield client


@pytest.fixture(scope="module")
def executors_agree(request, scenario, reference, small_sweep):
    """``check(where)``: the module's sweep on ``where`` ("threads", "processes" or a Dask
    client) equals its reference; on the cluster, so does ``opah.plan`` of the scenario."""
    k = getattr(request.module, "BEST_K", 25)

    def check(where):
        if where == "threads":
            assert small_sweep(scenario, k, threads=2) == reference
            return
        if where == "processes":
            # spawn: the parent's rayon threads must not be forked.
            ctx = multiprocessing.get_context("spawn")
            with ProcessPoolExecutor(2, mp_context=ctx) as ex:
                r = small_sweep(scenario, k, executor=ex)
            assert r.stats["executor"] == "ProcessPoolExecutor"
            assert r == reference
            return
        r = small_sweep(scenario, k, executor=where)
        assert r.stats["executor"] == "dask" and r.stats["workers"] == 2
        assert r == reference
        # The planner on the cluster: the same plan as in-process.
        a = opah.plan(scenario, keep=30)
        b = opah.plan(scenario, keep=30, executor=where)
        da, db = a.to_dict(), b.to_dict()
        for d in (da, db):
            d.pop("timings")
            d["settings"].pop("evaluated_pairs")
        assert a.status == "ok" and da == db

    return check
