"""A Dask ``LocalCluster`` for sweeps: quiet event loops, and a stop within a second.

Dask's defaults cost a sweep CPU that scales with the wall time, not with the work. Measured
on an idle 2-core machine over 10 s of tasks that only sleep, with a LocalCluster of 2
workers (see docs/cluster.md): the client's process (scheduler, nannies, client) used 0.48 s
and each worker's event loop 0.25 s with the profiler off, most of it the event-loop health
check every 20 ms; the profiler, which samples the running task's stack every 10 ms, adds
about as much again in every worker. :data:`QUIET` turns the profiler off and checks less
often: then 0.19 s and 0.07 s. Nothing a sweep uses depends on them (the dashboard's
profile page stays empty).

Closing a LocalCluster asks every worker to retire and waits for it: 1.75 s on an idle
cluster, more with a task running. When the ``with`` body raises (Ctrl-C, SIGTERM, an
error), its results are lost anyway, so :func:`local_cluster` kills the worker processes
first; the close then takes tens of milliseconds.
"""

from __future__ import annotations

import contextlib
import logging
import os
import signal
import warnings
from collections.abc import Iterator

#: Dask settings for the clusters opah starts (``opah --workers``, :func:`local_cluster`).
#: For a scheduler and workers started by hand, the same as environment variables:
#: ``DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED=False``,
#: ``DASK_DISTRIBUTED__ADMIN__TICK__INTERVAL=200ms``,
#: ``DASK_DISTRIBUTED__ADMIN__SYSTEM_MONITOR__INTERVAL=2s``.
QUIET = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "200ms",
    "distributed.admin.system-monitor.interval": "2s",
}


#: ``scheduler_kwargs`` of a LocalCluster with ``dashboard_address=None``: its scheduler still
#: serves HTTP (health, metrics), by default on port 8787; this puts it on any free port.
NO_DASHBOARD = {"dashboard_address": ":0"}


def _kill_workers(cluster) -> None:
    for nanny in list(getattr(cluster, "workers", {}).values()):
        pid = getattr(nanny, "pid", None)
        if pid:
            with contextlib.suppress(OSError):  # already gone
                os.kill(pid, signal.SIGKILL)


@contextlib.contextmanager
def local_cluster(workers: int, dashboard_address: str | None = ":0") -> Iterator:
    """A ``dask.distributed.Client`` of a new LocalCluster: ``workers`` processes × 1 thread,
    with :data:`QUIET`; closed on exit, its workers killed first when the body raised.

    ``dashboard_address``: ``":0"`` any free port (never the busy default 8787), None none
    (the scheduler's other HTTP routes, e.g. its health check, then on any free port: Dask
    would put them on 8787 and warn when that port is taken).
    """
    import dask
    from distributed import Client, LocalCluster

    with warnings.catch_warnings():
        # Dask's own start-up and shut-down noise (a busy default port, sockets it closes
        # late) is not the user's business; opah's warnings still reach the caller.
        warnings.simplefilter("ignore", ResourceWarning)
        warnings.filterwarnings("ignore", message="Port .* is already in use")
        with dask.config.set(QUIET):  # the nannies hand it to the worker processes they start
            cluster = LocalCluster(
                n_workers=workers,
                threads_per_worker=1,
                processes=True,
                dashboard_address=dashboard_address,
                scheduler_kwargs=NO_DASHBOARD if dashboard_address is None else None,
                # The workers' own log lines, e.g. a task of a sweep stopped by Ctrl-C asking
                # for the shipped spec the client already dropped ("Could not find data"):
                # a task's real failure reaches the client as its exception, and the CLI
                # reports it in one line.
                silence_logs=logging.CRITICAL,
            )
        with cluster:
            try:
                with Client(cluster) as client:
                    yield client
            except BaseException:
                _kill_workers(cluster)
                raise
