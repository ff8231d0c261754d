"""Where the blocks run: in this process, on a ``concurrent.futures.Executor``, or on Dask.

Each backend submits :func:`opah.engine.run.run_group` tasks and hands back completed ones;
the engine (:mod:`opah.engine.sweep`) merges their partials. There is no scheduler here:
the executor (or Dask's scheduler) places the tasks.

* :class:`InProcess`: two tasks at a time on helper threads (one when ``threads`` is given
  and differs from the global pool's size),
  the core's batch calls spread over ``threads`` rayon threads. With two, one task's Python work
  (draws, bounds, the best-K bookkeeping) runs while the other's core calls hold the cores;
  measured on Example 1 at 10⁵ pairs per polygon, about 10 % off a plan's wall time. The main
  thread only waits, with a timeout, so Ctrl-C reaches it at once; it then cancels the
  running core calls through a :class:`opah.CancelToken` (the core polls it per chunk of
  samples) and re-raises.
* :class:`Futures`: any ``concurrent.futures.Executor`` (e.g. ``ProcessPoolExecutor``); the
  spec is unpickled once per worker process.
* :class:`Dask`: a ``dask.distributed.Client``; the spec is scattered to every worker once.

Process and Dask workers default to one core thread per task, so workers sharing a machine
do not oversubscribe it. Every task of a sweep carries the sweep's ``sweep_id``, under which
the tasks that run in one process share their hints (:func:`opah.engine.run.shared_hints`).
:meth:`task_cost` times a few empty tasks: what one task costs the executor (scheduling,
shipping arguments and results), from which the engine sizes its groups of blocks.
"""

from __future__ import annotations

import asyncio
import concurrent.futures as cf
import logging
import os
import statistics
import time
import uuid

from .. import _core
from ..errors import OpahError
from . import threads as _threads
from .run import Shipped, cancel_sweep, noop, run_group

log = logging.getLogger(__name__)

#: Empty tasks timed by :meth:`task_cost` per round (submitted together, as a sweep's window
#: is), and the rounds, of which the median counts: one round of 8 measured 2.6–12.7 ms per
#: task on a loaded 2-core machine.
COST_PROBES = 4
COST_ROUNDS = 3
#: Seconds :meth:`Dask.cancel` waits for the workers to confirm the cancel. A worker that
#: does not answer by then (hung, stopped, its node unreachable) is not waited for: the stop
#: must not hang on it, and its task's result is dropped anyway.
CANCEL_TIMEOUT = 0.5
_POLL = 0.01  # seconds between looks at a Dask window's futures (tasks queue behind them)


def _probe(submit, wait_all) -> float:
    """Seconds per task: the median over ``COST_ROUNDS`` rounds of ``COST_PROBES`` empty tasks
    submitted at once (after one warm-up task)."""
    wait_all([submit()])
    rounds = []
    for _ in range(COST_ROUNDS):
        t0 = time.perf_counter()
        wait_all([submit() for _ in range(COST_PROBES)])
        rounds.append((time.perf_counter() - t0) / COST_PROBES)
    return statistics.median(rounds)


class InProcess:
    def __init__(self, spec, reducers, threads):
        # threads=n as many as the global pool's: that pool (the same threads).
        threads = _threads.pool_of(threads)
        self.spec, self.reducers, self.threads = spec, reducers, threads
        self.token = _core.CancelToken()
        # Two tasks only on rayon's global pool, where a task runs on its own thread and only
        # its core calls enter the pool. With ``threads=n`` the whole task runs inside
        # ``ThreadPool.install``; a worker waiting in one task's core call could then pick up
        # the other task and run it on top of its stack, and block on what the first holds.
        self.window = 2 if threads is None else 1
        self._pool = cf.ThreadPoolExecutor(self.window, thread_name_prefix="opah-sweep")
        self.workers = 1
        self.name = "in-process"
        self.sweep_id = uuid.uuid4().hex

    def task_cost(self) -> float:
        return 0.0  # a thread pool's hand-over: tasks stay one block each

    def lanes(self) -> list[str] | None:
        return None

    def submit(self, blocks, hints, worker=None):
        return self._pool.submit(
            run_group,
            self.spec,
            blocks,
            self.reducers,
            hints,
            self.threads,
            self.token,
            self.sweep_id,
        )

    def wait(self, futures, timeout):
        done, _ = cf.wait(futures, timeout=timeout, return_when=cf.FIRST_COMPLETED)
        return done

    def result(self, future):
        return future.result()

    def cancel(self, futures):
        self.token.cancel()
        for f in futures:
            f.cancel()
        cf.wait(futures)  # the running core call stops within one chunk of samples

    def close(self):
        self._pool.shutdown(wait=True)


class Futures:
    def __init__(self, executor: cf.Executor, spec, reducers, threads):
        self.executor = executor
        self.spec = Shipped(uuid.uuid4().hex, spec)
        self.reducers = reducers
        self.threads = 1 if threads is None else threads
        self.workers = getattr(executor, "_max_workers", None) or os.cpu_count() or 1
        self.window = 2 * self.workers
        self.name = type(executor).__name__
        self.sweep_id = self.spec.token

    def task_cost(self) -> float:
        return _probe(lambda: self.executor.submit(noop), cf.wait)

    def lanes(self) -> list[str] | None:
        return None

    def submit(self, blocks, hints, worker=None):
        return self.executor.submit(
            run_group, self.spec, blocks, self.reducers, hints, self.threads, None, self.sweep_id
        )

    def wait(self, futures, timeout):
        done, _ = cf.wait(futures, timeout=timeout, return_when=cf.FIRST_COMPLETED)
        return done

    def result(self, future):
        return future.result()

    def cancel(self, futures):
        for f in futures:
            f.cancel()

    def close(self):
        pass


class Dask:
    def __init__(self, client, spec, reducers, threads):
        from distributed import as_completed

        self.client = client
        self.reducers = reducers
        self.threads = 1 if threads is None else threads
        self.spec = client.scatter(spec, broadcast=True, hash=False)
        info = client.scheduler_info()
        n = sum(w.get("nthreads", 1) for w in info.get("workers", {}).values())
        self.workers = max(1, n)
        self.window = 2 * self.workers
        self.name = "dask"
        self.sweep_id = uuid.uuid4().hex
        # Results are fetched by the client's event loop as tasks finish, so the main
        # thread never waits inside a synchronous call into that loop (``Future.result``):
        # a Ctrl-C or SIGTERM there makes distributed log a traceback (its ``sync`` helper
        # is not interrupt-safe). The main thread only polls, in :meth:`wait`.
        self._finished = as_completed(loop=client.loop, with_results=True)
        self._results: dict = {}

    def task_cost(self) -> float:
        from distributed import wait

        return _probe(lambda: self.client.submit(noop, pure=False), wait)

    def lanes(self) -> list[str] | None:
        """One address per worker thread, for :class:`opah.engine.grouping.Lanes`."""
        workers = self.client.scheduler_info().get("workers", {})
        return [a for a in sorted(workers) for _ in range(max(1, workers[a].get("nthreads", 1)))]

    def submit(self, blocks, hints, worker=None):
        # A loose restriction: the worker that holds the polygon's cells, or any other if
        # that one is gone.
        where = {} if worker is None else {"workers": [worker], "allow_other_workers": True}
        future = self.client.submit(
            run_group,
            self.spec,
            blocks,
            self.reducers,
            hints,
            self.threads,
            None,
            self.sweep_id,
            pure=False,
            **where,
        )
        self._finished.add(future)
        return future

    def wait(self, futures, timeout):
        # Polled, not ``distributed.wait``: a Ctrl-C or SIGTERM then lands in this sleep.
        deadline = time.monotonic() + timeout
        while True:
            if self._finished.has_ready():
                # A task's error is raised here, as Future.result would.
                for f, res in self._finished.next_batch(block=False):
                    self._results[f] = res
            done = {f for f in futures if f in self._results}
            if done or time.monotonic() >= deadline:
                return done
            time.sleep(_POLL)

    def result(self, future):
        return self._results.pop(future)

    def cancel(self, futures):
        self.client.cancel(list(futures))
        # A cancelled future's task that already runs goes on to its end (a group may take
        # seconds) and holds its worker, which then closes slowly: its cancel token stops it
        # within one chunk of samples. Workers that are gone are ignored; ones that do not
        # answer within CANCEL_TIMEOUT are not waited for (``callback_timeout`` bounds the
        # synchronous call; the message still reaches them if they come back).
        try:
            self.client.run(
                cancel_sweep, self.sweep_id, on_error="ignore", callback_timeout=CANCEL_TIMEOUT
            )
        except (TimeoutError, asyncio.TimeoutError):  # the same class from Python 3.11 on
            log.debug(
                "sweep %s: not every worker confirmed the cancel within %.1f s",
                self.sweep_id,
                CANCEL_TIMEOUT,
            )

    def close(self):
        self._finished.clear()
        self._results.clear()
        self.client.cancel([self.spec])


def _is_dask_client(obj) -> bool:
    mod = type(obj).__module__ or ""
    return mod.startswith("distributed") and hasattr(obj, "scatter") and hasattr(obj, "submit")


def backend(executor, spec, reducers, threads):
    """The backend for ``executor`` (None, a concurrent.futures.Executor, a Dask Client)."""
    if executor is None:
        return InProcess(spec, reducers, threads)
    if _is_dask_client(executor):
        return Dask(executor, spec, reducers, threads)
    if isinstance(executor, cf.Executor):
        return Futures(executor, spec, reducers, threads)
    raise OpahError(
        "executor: expected None, a concurrent.futures.Executor or a dask.distributed.Client, "
        f"got {type(executor).__name__}"
    )
