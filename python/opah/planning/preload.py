"""What a plan loads on first use, imported before a time budget's clock starts.

A process's first plan imports scipy's and fastcluster's clustering (about 0.35 s), on a
refinement scipy.optimize (about 0.5 s), and on its first route OMPL and NLopt (about
0.1 s). Inside a short budget that is most of it. So :func:`opah.plan` with a
``time_budget`` calls :func:`preload` before its clock starts: the budget (and
``timings["total"]``) is the planning's; the imports' seconds, paid once per process, are
``timings["preload"]`` (0 once they are loaded). ``opah plan --time-budget`` does the same.
"""

from __future__ import annotations

import importlib
import sys
import time

#: The modules a plan may import on first use; the optional ones are skipped when absent.
MODULES = (
    "scipy.cluster.hierarchy",
    "fastcluster",
    "scipy.optimize",
    "ompl.base",
    "ompl.geometric",
    "ompl.util",
    "nlopt",
    "opah.planning.refine",
    "opah.planning.joint_refine",
)


def preload() -> list[str]:
    """Imports :data:`MODULES` that are installed; returns the ones imported."""
    done = []
    for name in MODULES:
        try:
            importlib.import_module(name)
        except ImportError:
            continue
        done.append(name)
    return done


def preload_seconds() -> float:
    """:func:`preload`, timed: the seconds it took (about 0 when every module is loaded)."""
    if all(name in sys.modules for name in MODULES):
        return 0.0
    t0 = time.perf_counter()
    preload()
    return time.perf_counter() - t0
