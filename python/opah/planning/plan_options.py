"""The arguments of one :func:`opah.plan` call, checked, with the clock its exits read; and
the settings an "auto" plan's fallbacks add to every exit."""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

__all__ = ["PlanOptions", "with_tail"]


@dataclass(frozen=True)
class PlanOptions:
    """The arguments of one :func:`plan` call, checked, and when it started."""

    seed: object
    refine: bool | str
    progress: Callable[[int, int], None] | None
    keep: int
    clusters: int | None
    distance: float | None
    method: str
    sampling: str
    executor: object
    threads: int | None
    arm_clearance: float | None
    arm_options: dict
    time_budget: float | None
    t_start: float  # when this (part of the) plan started: the sweep's deadline counts from it
    t_plan: float  # when plan()'s clock started: ``timings["total"]`` counts from it
    preload: float = 0.0  # seconds of imports before the clock started (a budget's)

    def restarted(self, time_budget: float | None) -> PlanOptions:
        """The options of a fallback family planned now within ``time_budget``."""
        return dataclasses.replace(self, time_budget=time_budget, t_start=time.perf_counter())

    def root(self, sc) -> np.random.SeedSequence:
        """The sweep's root seed: a SeedSequence given is the root as it is; else the
        scenario's (validated) seed."""
        if isinstance(self.seed, np.random.SeedSequence):
            return self.seed
        return np.random.SeedSequence(sc.seed)

    def left(self, at_least: float) -> float | None:
        """Seconds of the budget left (at least ``at_least``), or None without a budget."""
        if self.time_budget is None:
            return None
        return max(float(self.time_budget) - (time.perf_counter() - self.t_plan), at_least)

    def total(self, timings: dict) -> dict:
        """``timings`` with ``total``: the seconds since :func:`plan` was called."""
        out = {**timings, "total": time.perf_counter() - self.t_plan}
        if self.preload:
            out["preload"] = self.preload
        return out


def with_tail(settings: dict, tail: dict, sc) -> dict:
    """``settings`` with what "auto" asked for: ``tail``, and then the family that won."""
    if not tail:
        return settings
    out = {**settings, **tail}
    out.setdefault("family", sc.candidates)
    return out
