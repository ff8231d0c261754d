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


def free_reason(sc: Scenario) -> str:
    """The one line of an infeasible free sweep."""
    return (
        f"no pair of the {sc.samples} free polygons (A, B drawn in the "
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
