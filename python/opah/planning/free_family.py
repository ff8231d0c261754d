"""The ``"free"`` family in the planner: the kept pairs' polygons, and why none cleared.

A free sweep (:mod:`opah.engine.free_block`) keeps pairs by (polygon slot 0, sample index);
each sample's polygon (start, A, B, goal) is regenerated from its index
(:meth:`opah.engine.free_stream.FreeStream.polygons_of`), so the later stages — certify,
clustering, choice, the whole-arm check, refinement — work on every kept pair's own polygon.
The pairing and clustering keep the paper's meaning: a pair is r(λ) and r(λ*) on one sampled
polygon; clustering runs on the features (Eq. 6) of all kept curves, whatever their polygon,
and a pair is a candidate when its two curves share a cluster.
"""

from __future__ import annotations

import numpy as np

from ..control_region import region_of
from ..engine.free_block import FreeSweepSpec
from ..scenario import Scenario


def is_free(sc: Scenario) -> bool:
    return sc.candidates == "free"


def row_polygons(
    sc: Scenario, samples: np.ndarray, root: np.random.SeedSequence, sampling: str, block_size: int
) -> np.ndarray | None:
    """(K, 4, 3) the polygons of the kept free samples ``samples`` (K,); None for the
    paper's families (whose polygon is ``sc.polygons()[polygon]``)."""
    if not is_free(sc):
        return None
    spec = FreeSweepSpec.of(sc, root, sampling, block_size)
    return spec.stream.polygons_of(samples)


def free_reason(sc: Scenario, samples: int | None = None) -> str:
    """The one line of an infeasible free sweep (of ``samples`` polygons: default all)."""
    n = sc.samples if samples is None else samples
    return (
        f"no pair of the {n} free polygons (A, B drawn in the "
        f"{region_of(sc).describe()}) keeps the margin {sc.margin:g}; set control_region, "
        "draw more samples, or give via points"
    )


def candidate_polygons(result) -> np.ndarray:
    """(K, 4, 3) the polygon of each row of ``result.candidates``: for the free family the
    row's own (start, A, B, goal, from its ``a``, ``b`` columns), else the scenario's polygon
    the row names."""
    sc, c = result.scenario, result.candidates
    if c.a is not None and c.b is not None:
        k = len(c.a)
        return np.stack(
            [np.broadcast_to(sc.start, (k, 3)), c.a, c.b, np.broadcast_to(sc.goal, (k, 3))], axis=1
        )
    return sc.polygons()[np.asarray(c.polygon, dtype=np.int64)]


def cbc_polygons(result) -> np.ndarray:
    """(m, 4, 3) the polygons of ``result.cbc``'s rows: for a free result with a pair, the
    chosen pair's own polygon (what its CBC row describes), else the scenario's."""
    if is_free(result.scenario) and result.pair is not None:
        return np.asarray(result.pair.best.control_points, dtype=np.float64)[None]
    return result.scenario.polygons()


#: A budgeted free sweep first evaluates this many samples (the start of block 0).
PREFIX = 256


def prefix_sweep(sc: Scenario, run, deadline: float):
    """(swept, samples evaluated) of a budgeted free sweep whose first block would not
    complete by ``deadline``, or None to sweep the whole family.

    A free sweep's first n samples are the first n rows of its block 0, whatever the number
    of samples (:mod:`opah.engine.free_stream`: the block's variates are drawn in order), so
    a sweep of ``sc`` with n samples evaluates a *partial first block*, the same curves.
    ``run(scenario)`` sweeps one (the planner's screen, with the deadline). The first
    :data:`PREFIX` samples are swept and timed; when the whole first block, at that rate,
    would not fit in the time left, as many samples as fit in 80 % of it are swept instead
    (the prefix's own result if they do not complete), and that is the sweep's result. A
    budget that fits the first block sweeps the family as usual (the prefix's few
    milliseconds are then spent twice)."""
    import time

    from ..engine.stream import BLOCK_SIZE

    n = min(PREFIX, sc.samples)
    t0 = time.perf_counter()
    first = run(sc.replace(samples=n))
    per = (time.perf_counter() - t0) / n
    if not first.stats["complete"]:
        return None
    if n == sc.samples:
        return first, n
    left = deadline - time.perf_counter()
    if per * min(BLOCK_SIZE, sc.samples) < left:
        return None
    more = min(int(0.8 * left / per), BLOCK_SIZE - 1, sc.samples)
    if more > n:
        bigger = run(sc.replace(samples=more))
        if bigger.stats["complete"]:
            return bigger, more
    return first, n
