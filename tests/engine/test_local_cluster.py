"""opah's LocalCluster (quiet settings on the workers, killed when interrupted) and the
cancel token that stops a Dask sweep's running tasks on their workers."""

from __future__ import annotations

import os
import signal
import time
import uuid

import pytest

import opah
from opah.engine.reducers import BestPairs, ValidCounts
from opah.engine.run import cancel_sweep, run_group
from opah.engine.spec import SweepSpec
from opah.engine.stream import Stream, root_seed
from opah.errors import Cancelled
from opah.paper.examples import paper

distributed = pytest.importorskip("distributed")
dask = pytest.importorskip("dask")

from opah.engine.local import QUIET, local_cluster  # noqa: E402


@pytest.fixture(scope="module")
def scenario():
    return paper(1, candidates=[[0, 1], [14, 15]], samples=600, seed=7)


def test_a_cancelled_sweep_stops_its_tasks_and_only_its_own(scenario):
    spec = SweepSpec(scenario, Stream(root_seed(7), 600, scenario.shape_box, block_size=256))
    reducers = (ValidCounts(), BestPairs(5))
    blocks = spec.blocks()
    stopped, other = uuid.uuid4().hex, uuid.uuid4().hex
    cancel_sweep(stopped)
    with pytest.raises(Cancelled):
        run_group(spec, blocks, reducers, threads=1, sweep_id=stopped)
    parts, _ = run_group(spec, blocks, reducers, threads=1, sweep_id=other)
    assert int(parts[0].valid_curves.sum()) > 0


def test_local_cluster_workers_run_quiet_and_give_the_in_process_result(scenario):
    ref = opah.sweep(scenario, reducers=("counts", "summary", "best"), threads=1)
    with local_cluster(2, dashboard_address=None) as client:
        got = client.run(lambda: {k: dask.config.get(k) for k in QUIET})
        assert list(got.values()) == [QUIET, QUIET]
        r = opah.sweep(scenario, reducers=("counts", "summary", "best"), executor=client)
    assert r.stats["executor"] == "dask" and r.stats["workers"] == 2
    assert r == ref


def _sleep(seconds: float) -> None:
    time.sleep(seconds)


def test_local_cluster_kills_busy_workers_when_its_body_raises():
    with pytest.raises(KeyboardInterrupt), local_cluster(2, dashboard_address=None) as client:
        pids = sorted(client.run(os.getpid).values())
        procs = [n.process.process for n in client.cluster.workers.values()]
        busy = [client.submit(_sleep, 600, pure=False) for _ in pids]
        deadline = time.monotonic() + 60
        while sum(len(v) for v in client.processing().values()) < len(busy):
            assert time.monotonic() < deadline, "the tasks never started"
            time.sleep(0.05)
        t0 = time.monotonic()
        raise KeyboardInterrupt
    # Killed, not retired: Dask's own close asks a busy worker to retire and kills it only
    # after its timeout (4.2 s measured here, against 0.17 s for the kill).
    assert time.monotonic() - t0 < 3.0
    assert sorted(p.pid for p in procs) == pids
    assert [p.exitcode for p in procs] == [-signal.SIGKILL] * len(pids)


def _cancelled(sweep_id: str) -> bool:
    from opah.engine.run import sweep_token

    return sweep_token(sweep_id).is_cancelled


def test_a_stopped_worker_does_not_hold_a_dask_cancel(scenario):
    import threading

    from opah.engine.executors import CANCEL_TIMEOUT, Dask

    spec = SweepSpec(scenario, Stream(root_seed(7), 600, scenario.shape_box, block_size=256))
    with local_cluster(2, dashboard_address=None) as client:
        be = Dask(client, spec, (ValidCounts(),), None)
        hung, alive = client.cluster.workers.values()
        os.kill(hung.pid, signal.SIGSTOP)  # a worker that never answers, as a hung one
        try:
            took: list[float] = []

            def stop():
                t0 = time.monotonic()
                be.cancel([])
                took.append(time.monotonic() - t0)

            caller = threading.Thread(target=stop, daemon=True)
            caller.start()
            caller.join(30)  # without a bound it waits for as long as the worker is stopped
            assert took, "Dask.cancel waited for the stopped worker"
            # Unbounded, the call waits as long as the worker is stopped (the 30 s join); the
            # bound's own figure (CANCEL_TIMEOUT) is measured by benches/stop_bench.py.
            assert took[0] < CANCEL_TIMEOUT + 5.0, took
            # The worker that answers got the cancel.
            got = client.run(_cancelled, be.sweep_id, workers=[alive.worker_address])
            assert got == {alive.worker_address: True}
        finally:
            os.kill(hung.pid, signal.SIGCONT)
        be.close()


def test_no_dashboard_keeps_the_scheduler_off_the_busy_default_port():
    import contextlib
    import socket
    import warnings

    from opah.engine.local import NO_DASHBOARD

    with contextlib.ExitStack() as stack:
        held = stack.enter_context(socket.socket())
        with contextlib.suppress(OSError):  # already taken by someone else: busy either way
            held.bind(("", 8787))
            held.listen()
        # Without NO_DASHBOARD, dashboard_address=None still puts the scheduler's HTTP
        # routes on 8787 and warns "Port 8787 is already in use".
        with warnings.catch_warnings(record=True) as seen:
            warnings.simplefilter("always")
            with distributed.LocalCluster(
                n_workers=1,
                processes=False,
                dashboard_address=None,
                scheduler_kwargs=NO_DASHBOARD,
            ) as cluster:
                port = cluster.scheduler.http_server.port
    assert port != 8787
    assert not [w for w in seen if "8787" in str(w.message)]
