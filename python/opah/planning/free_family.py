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
