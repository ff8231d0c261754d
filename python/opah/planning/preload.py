"""What a plan loads on first use, imported ahead of a time budget's clock.

A process's first plan imports scipy's and fastcluster's clustering (about 0.35 s) and, on
its first route, OMPL and NLopt (about 0.1 s). Inside a short budget that is most of it;
``opah plan --time-budget`` imports them before it starts the plan, so the budget is the
planning's. A library user can call :func:`preload` before a budgeted :func:`opah.plan`.
"""

from __future__ import annotations

import importlib

#: The modules a plan may import on first use; the optional ones are skipped when absent.
MODULES = ("scipy.cluster.hierarchy", "fastcluster", "ompl.base", "ompl.geometric", "nlopt")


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
