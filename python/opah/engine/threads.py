"""How many rayon threads the core's batch calls use, per call.

``threads=None`` means ``OPAH_NUM_THREADS`` if set, else rayon's global pool (all cores, or
``RAYON_NUM_THREADS``). A number n runs the work on a cached pool of n threads
(``opah._core.ThreadPool``), 1 ≤ n ≤ :data:`MAX_THREADS`. Results never depend on it: the
batch calls are per curve.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable
from typing import TypeVar

from .. import _core
from ..errors import OpahError

# More threads than this is a typo (10**6 would spend tens of seconds starting them, then
# fail); the results never depend on the count, so nothing is lost by refusing.
MAX_THREADS = 1024

_pools: dict[int, _core.ThreadPool] = {}
_lock = threading.Lock()
_T = TypeVar("_T")


def resolve(threads) -> int | None:
    """The thread count to use: ``threads``, else OPAH_NUM_THREADS, else None (global pool)."""
    if threads is None:
        env = os.environ.get("OPAH_NUM_THREADS", "").strip()
        if not env:
            return None
        try:
            threads = int(env)
        except ValueError:
            raise OpahError(f"OPAH_NUM_THREADS: expected an integer ≥ 1, got {env!r}") from None
        name = "OPAH_NUM_THREADS"
    else:
        name = "threads"
    if isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
        raise OpahError(f"{name}: expected an integer ≥ 1, got {threads!r}")
    if threads > MAX_THREADS:
        raise OpahError(f"{name}: at most {MAX_THREADS} threads, got {threads}")
    return threads


def pool_of(threads: int | None) -> int | None:
    """``threads`` as :func:`run` takes it, None when it is rayon's global pool's size: the
    same number of threads, and the global pool lets a caller's Python threads share it
    (the in-process sweep then runs two tasks at a time)."""
    if threads is not None and threads == _core.global_threads():
        return None
    return threads


def run(threads: int | None, fn: Callable[[], _T]) -> _T:
    """``fn()`` with the core's parallel work on ``threads`` threads (None: the global pool)."""
    if threads is None:
        return fn()
    with _lock:
        pool = _pools.get(threads)
        if pool is None:
            pool = _pools[threads] = _core.ThreadPool(threads)
    return pool.install(fn)
