"""glibc's heap in a Dask worker: give back the thresholds the nanny's environment took away.

A Dask nanny starts its worker with ``MALLOC_TRIM_THRESHOLD_=65536`` (Dask's default
``distributed.nanny.pre-spawn-environ``, to hand freed memory back to the system). Setting
any ``MALLOC_*_`` parameter switches off glibc's dynamic mmap threshold, so every array over
128 KiB is a fresh ``mmap`` that faults its pages in again and is unmapped when freed. A
block's arrays (8192 pairs: 0.4 MiB of draws, margins, bounds) are exactly that size: measured
on Example 1, a task of 16 blocks took 5,700 page faults with the variable set and 2 without,
and about 1.5× the CPU time.

:func:`restore_dynamic_thresholds` sets, once per process, the thresholds glibc's dynamic
rule settles at for such arrays (mmap above 32 MiB, trim above 64 MiB): the worker then
reuses a block's memory for the next, and gives back what it holds above 64 MiB, which a
sweep's flat memory never reaches. It acts only
when ``MALLOC_TRIM_THRESHOLD_`` is set and ``MALLOC_MMAP_THRESHOLD_`` is not (a user who set
the mmap threshold meant it); elsewhere (not glibc, in-process sweeps) it does nothing.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import threading

_M_TRIM_THRESHOLD = -1  # glibc's <malloc.h>
_M_MMAP_THRESHOLD = -3
MMAP_THRESHOLD = 32 << 20  # glibc's DEFAULT_MMAP_THRESHOLD_MAX on 64-bit
TRIM_THRESHOLD = 2 * MMAP_THRESHOLD  # the dynamic rule's trim = 2 × mmap threshold

_done = False
_lock = threading.Lock()


def _tuned_by_environment() -> bool:
    return "MALLOC_TRIM_THRESHOLD_" in os.environ and "MALLOC_MMAP_THRESHOLD_" not in os.environ


def restore_dynamic_thresholds() -> bool:
    """Once per process: glibc's thresholds as they adapt without ``MALLOC_TRIM_THRESHOLD_``.

    Returns True when they were set (now or before).
    """
    global _done
    if _done:
        return True
    with _lock:
        if _done or not _tuned_by_environment():
            return _done
        try:
            libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
            mallopt = libc.mallopt
        except (OSError, AttributeError):  # not glibc: nothing to restore
            return False
        mallopt.argtypes = (ctypes.c_int, ctypes.c_int)
        mallopt.restype = ctypes.c_int
        _done = bool(mallopt(_M_MMAP_THRESHOLD, MMAP_THRESHOLD)) and bool(
            mallopt(_M_TRIM_THRESHOLD, TRIM_THRESHOLD)
        )
        return _done
