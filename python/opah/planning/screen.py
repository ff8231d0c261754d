"""Stage 1, screen: the certified margin check of every curve, on the sweep engine.

Every sampled curve is checked against the margin (paper Algorithm 3); the best-K reducer
then computes metrics only for valid pairs whose certified OP bound can still beat the K-th
best OP_sum (stage 2, rank, happens inside the same blocks). Memory is O(K + block).
"""

from __future__ import annotations

from ..engine import BestPairs, SweepResult, ValidCounts, sweep


def screen(
    scenario,
    *,
    keep: int,
    sampling: str,
    executor=None,
    threads=None,
    progress=None,
    seed=None,
    deadline: float | None = None,
) -> SweepResult:
    """The sweep with the planner's reducers: counts per polygon and the best ``keep`` pairs
    (of the blocks done by ``deadline``, a ``time.perf_counter()`` value, when given)."""
    return sweep(
        scenario,
        seed=seed,
        executor=executor,
        threads=threads,
        progress=progress,
        reducers=(ValidCounts(), BestPairs(keep)),
        sampling=sampling,
        deadline=deadline,
    )
