"""``--workers N`` / ``--scheduler ADDRESS``: where ``opah plan`` and ``opah sweep`` run.

``--workers N`` starts a Dask ``LocalCluster`` of N worker processes with one thread each
(each task then runs the core on one thread, so N workers use N cores), with
:func:`opah.engine.local.local_cluster`'s quiet settings and fast stop. N may not exceed the
cores this process may run on (``os.sched_getaffinity``): more processes would only contend
for them. ``--scheduler`` connects to a running Dask scheduler (``tcp://host:8786``, e.g.
one started by hand or by dask-jobqueue on SLURM; see docs/cluster.md); the address is
checked before connecting, and a scheduler that does not answer within 10 s is an error.
Neither: in this process, on ``--threads`` (default all) cores.
"""

from __future__ import annotations

import argparse
import contextlib
import logging
import os

from ..errors import OpahError
from .common import UsageError, count

#: Seconds to wait for ``--scheduler`` to answer.
CONNECT_TIMEOUT = 10


def machine_cores() -> int:
    """Cores this process may run on (its CPU affinity; ``os.cpu_count()`` where unknown)."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # pragma: no cover - no sched_getaffinity (macOS)
        return os.cpu_count() or 1


def worker_count(text: str) -> int:
    """An argparse type: 1 ≤ N ≤ the machine's cores."""
    n = count(1)(text)
    cores = machine_cores()
    if n > cores:
        raise argparse.ArgumentTypeError(
            f"{n} worker processes on a machine with {cores} cores; use at most {cores} "
            "(workers on other machines: start them there and pass --scheduler)"
        )
    return n


def add_arguments(p) -> None:
    g = p.add_argument_group("where to run")
    g.add_argument(
        "--workers",
        type=worker_count,
        help="start a local Dask cluster of N processes (at most this machine's cores)",
    )
    g.add_argument("--scheduler", help="address of a running Dask scheduler (tcp://host:8786)")
    g.add_argument("--threads", type=count(1), help="core threads in this process (default: all)")


def check_scheduler_address(address: str) -> str:
    """``address`` if Dask can dial it (``scheme://host:port``, scheme optional, tcp by default),
    else a :class:`UsageError` naming ``--scheduler``."""
    from distributed.comm.addressing import parse_address, parse_host_port
    from distributed.comm.registry import backends

    hint = "expected an address like tcp://host:8786"
    try:
        scheme, loc = parse_address(address)
    except (ValueError, TypeError):
        raise UsageError(f"--scheduler {address!r}: {hint}") from None
    if scheme not in backends:
        known = ", ".join(sorted(backends))
        raise UsageError(f"--scheduler {address!r}: unknown protocol {scheme!r} (known: {known})")
    if scheme == "inproc":
        raise UsageError(f"--scheduler {address!r}: an in-process address; {hint}")
    try:
        host, port = parse_host_port(loc)
    except (ValueError, TypeError) as exc:
        raise UsageError(f"--scheduler {address!r}: {hint} ({exc})") from None
    if not host:
        raise UsageError(f"--scheduler {address!r}: no host; {hint}")
    if not 0 < port < 65536:
        raise UsageError(f"--scheduler {address!r}: port {port} is not in 1…65535")
    return address


@contextlib.contextmanager
def executor_from(args):
    """Yields None (in-process) or a ``dask.distributed.Client``; closes what it started."""
    if args.workers is not None and args.scheduler:
        raise OpahError("--workers and --scheduler: give one, not both")
    if args.workers is None and not args.scheduler:
        yield None
        return
    try:
        from distributed import Client
    except ImportError:
        raise OpahError(
            "--workers/--scheduler need dask.distributed: pip install 'opah[dask]'"
        ) from None
    # Dask logs every worker start and stop at INFO; keep the command's output clean.
    logging.getLogger("distributed").setLevel(logging.ERROR)
    if args.scheduler:
        address = check_scheduler_address(args.scheduler)
        try:
            client = Client(address, timeout=CONNECT_TIMEOUT)
        except (OSError, ValueError) as exc:
            reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise OpahError(f"--scheduler: cannot connect to {address} ({reason})") from None
        with client:
            yield client
        return
    from ..engine.local import local_cluster

    with local_cluster(args.workers) as client:
        yield client
