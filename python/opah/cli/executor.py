"""``--workers N`` / ``--scheduler ADDRESS``: where ``opah plan`` and ``opah sweep`` run.

``--workers N`` starts a Dask ``LocalCluster`` of N worker processes with one thread each
(each task then runs the core on one thread, so N workers use N cores); ``--scheduler``
connects to a running Dask scheduler (e.g. one started by dask-jobqueue on SLURM). Neither:
in this process, on ``--threads`` (default all) cores.
"""

from __future__ import annotations

import contextlib
import logging

from ..errors import OpahError


def add_arguments(p) -> None:
    g = p.add_argument_group("where to run")
    g.add_argument("--workers", type=int, help="start a local Dask cluster of N processes")
    g.add_argument("--scheduler", help="address of a running Dask scheduler (tcp://host:8786)")
    g.add_argument("--threads", type=int, help="core threads in this process (default: all)")


@contextlib.contextmanager
def executor_from(args):
    """Yields None (in-process) or a ``dask.distributed.Client``; closes what it started."""
    if args.workers is not None and args.scheduler:
        raise OpahError("--workers and --scheduler: give one, not both")
    if args.workers is None and not args.scheduler:
        yield None
        return
    if args.workers is not None and args.workers < 1:
        raise OpahError(f"--workers: must be ≥ 1, got {args.workers}")
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise OpahError(
            "--workers/--scheduler need dask.distributed: pip install 'opah[dask]'"
        ) from None
    # Dask logs every worker start and stop at INFO; keep the command's output clean.
    logging.getLogger("distributed").setLevel(logging.WARNING)
    if args.scheduler:
        try:
            client = Client(args.scheduler, timeout=10)
        except OSError as exc:
            raise OpahError(f"--scheduler: cannot connect to {args.scheduler} ({exc})") from None
        with client:
            yield client
        return
    with (
        LocalCluster(
            n_workers=args.workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
        ) as cluster,
        Client(cluster) as client,
    ):
        yield client
